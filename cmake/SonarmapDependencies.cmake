# Core: Eigen and TBB only. The io and sim components bring their heavier dependencies.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PNG REQUIRED)
# libdeflate (Debian libdeflate-dev): the fast inflate of grey sonar PNGs (io/png_grey_fast.cpp).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
find_package(octomap REQUIRED)
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
find_package(embree 3 REQUIRED)
find_package(assimp REQUIRED)
find_package(CLI11 REQUIRED)
# Debian's OpenVDB ships its FindOpenVDB.cmake module here.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)
# xxHash (Debian libxxhash-dev), header-only here (XXH_INLINE_ALL): the map file's checksums.
find_path(XXHASH_INCLUDE_DIR xxhash.h)
if(NOT XXHASH_INCLUDE_DIR)
  message(FATAL_ERROR "xxhash.h not found: install libxxhash-dev (scripts/setup.sh); the map file's checksums use XXH3")
endif()
