#pragma once
// Internal (not installed): the fast path of io::decodeGreyPng for the PNGs sonar datasets hold —
// grey, 8 or 16 bit, not interlaced — with libdeflate's inflate (2–3× zlib's) and our own row
// unfiltering, and libpng, the reference, for everything else.
//
// Contract: decodeGreyPngFast either returns true with `out` holding exactly what libpng decodes
// (the same size, bit depth and samples), or returns false having promised nothing, and the caller
// decodes the bytes with libpng. It accepts only files it fully checks: the signature, IHDR first,
// every chunk's length, name and CRC (fuzz builds skip CRCs, as they make libpng skip them), one run
// of IDAT chunks whose zlib stream inflates to exactly the image (Adler-32 checked, no byte left
// over), filter types 0–4, IEND. Anything else — another colour type or bit depth, interlacing,
// PLTE or an unknown critical chunk, a damaged or truncated file — returns false, so libpng's
// acceptance rules and its error messages stay what they were (docs/bad_input.md). The png fuzz
// target checks the contract on every input the fast path accepts (fuzz/png_fuzz.cpp).
#include <cstddef>
#include <cstdint>
#include <string>

#include "sonarmap/io/png_image.h"

namespace sonarmap::io::detail {

bool decodeGreyPngFast(const std::uint8_t* data, std::size_t size, GreyPng& out);

// libpng alone (the path before the fast one, and its reference in tests and the fuzz target).
GreyPng decodeGreyPngWithLibpng(const std::uint8_t* data, std::size_t size, const std::string& name);

}  // namespace sonarmap::io::detail
