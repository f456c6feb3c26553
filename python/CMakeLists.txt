# The `sonarmap` Python module: thin pybind11 bindings over the C++ library, one file per module
# under src/. Built into <build>/python (PYTHONPATH for the tests), installed into the prefix's
# site-packages by `cmake --install`. SONARMAP_PYTHON_MODULE_DIR tells tests/ whether it was built.
set(SONARMAP_PYTHON_MODULE_DIR "" PARENT_SCOPE)
set(SONARMAP_PYTHON_SKIP_REASON "" PARENT_SCOPE)
set(SONARMAP_PYTHON_EXECUTABLE "" PARENT_SCOPE)

include(GNUInstallDirs)

# A macro: its return() leaves this file.
macro(sonarmap_python_skip reason)
  message(STATUS "sonarmap Python module: skipped (${reason})")
  set(SONARMAP_PYTHON_SKIP_REASON "${reason}" PARENT_SCOPE)
  return()
endmacro()

if(NOT SONARMAP_BUILD_PYTHON)
  sonarmap_python_skip("SONARMAP_BUILD_PYTHON is OFF")
endif()
if(SONARMAP_SANITIZE)
  sonarmap_python_skip("sanitizer build: a sanitized extension does not load into a plain interpreter")
endif()

# The interpreter: the first python3 that imports numpy. Debian's python3-numpy and python3-pybind11
# are for /usr/bin/python3; a pyenv or virtualenv python3 earlier on PATH usually has neither.
if(NOT DEFINED Python_EXECUTABLE)
  find_program(SONARMAP_PATH_PYTHON3 python3)
  foreach(candidate IN ITEMS "${SONARMAP_PATH_PYTHON3}" /usr/bin/python3)
    if(candidate AND EXISTS "${candidate}")
      execute_process(COMMAND "${candidate}" -c "import numpy" RESULT_VARIABLE has_numpy OUTPUT_QUIET ERROR_QUIET)
      if(has_numpy EQUAL 0)
        set(Python_EXECUTABLE "${candidate}" CACHE FILEPATH "Python interpreter of the sonarmap module")
        break()
      endif()
    endif()
  endforeach()
endif()
find_package(Python 3 COMPONENTS Interpreter Development.Module QUIET)
if(NOT Python_FOUND)
  sonarmap_python_skip("no Python 3 interpreter with development headers (Debian: python3-dev)")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND)
  sonarmap_python_skip("pybind11 not found (Debian: pybind11-dev)")
endif()

file(GLOB binding_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no link-time optimisation (minutes on a 2-core machine for little gain in glue code).
pybind11_add_module(sonarmap_python MODULE NO_EXTRAS ${binding_sources})
set_target_properties(sonarmap_python PROPERTIES
  OUTPUT_NAME sonarmap
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(sonarmap_python PRIVATE sonarmap::sonarmap)
sonarmap_target_defaults(sonarmap_python)

# Installed beside the interpreter's own packages under the prefix (Debian: lib/python3.X/dist-packages),
# finding the sonarmap libraries in <prefix>/lib through a relative RPATH.
execute_process(COMMAND "${Python_EXECUTABLE}" -c
                  "import sysconfig; print(sysconfig.get_path('platlib', vars={'platbase': '.', 'base': '.'}))"
                OUTPUT_VARIABLE default_site OUTPUT_STRIP_TRAILING_WHITESPACE)
string(REGEX REPLACE "^\\./" "" default_site "${default_site}")
string(REGEX REPLACE "^local/" "" default_site "${default_site}")  # Debian's posix_local scheme
if(NOT default_site)
  set(default_site "${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages")
endif()
set(SONARMAP_PYTHON_INSTALL_DIR "${default_site}" CACHE STRING "Install directory of the Python module, relative to the prefix")
file(RELATIVE_PATH to_lib "/prefix/${SONARMAP_PYTHON_INSTALL_DIR}" "/prefix/${CMAKE_INSTALL_LIBDIR}")
set_target_properties(sonarmap_python PROPERTIES INSTALL_RPATH "$ORIGIN/${to_lib}")
install(TARGETS sonarmap_python LIBRARY DESTINATION ${SONARMAP_PYTHON_INSTALL_DIR})

message(STATUS "sonarmap Python module: ${Python_EXECUTABLE} (${Python_VERSION}), installs into ${SONARMAP_PYTHON_INSTALL_DIR}")
set(SONARMAP_PYTHON_MODULE_DIR ${PROJECT_BINARY_DIR}/python PARENT_SCOPE)
set(SONARMAP_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)
