#pragma once
// <immintrin.h> for the SIMD loops, which are compiled per function by target attributes. GCC 12's
// AVX-512 intrinsics start from _mm512_undefined_*(), which -Wuninitialized flags (GCC bug 105593);
// the values are fully overwritten. The pragmas hold for the rest of the including file.
#pragma GCC diagnostic ignored "-Wuninitialized"
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC only; clang has no such group
#endif
#include <immintrin.h>
