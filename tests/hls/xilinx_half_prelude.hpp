// Force-included (g++ -include) before Xilinx's open-source C simulation headers,
// and only where they need it (tests/hls/CMakeLists.txt tries them without it
// first; a Vitis HLS installation, which ships hls_half.h, never gets it).
//
// Xilinx/HLS_arbitrary_Precision_Types at 47fda8396776 (the commit the
// declarations record was written from) declares assignments from `half` without
// a guard in ap_int_ref.h (ap_concat_ref, ap_range_ref, ap_bit_ref) and
// ap_fixed_ref.h (af_range_ref), while ap_common.h declares `half` only under
// _AP_ENABLE_HALF_, which the open-source release leaves undefined (defining it
// pulls in hls_half.h, which that repository does not have). So `#include
// <ap_int.h>` fails with "'half' has not been declared" (g++ 12, -std=c++14).
//
// This declares `half` as an opaque type that nothing converts to: those four
// operator= overloads can then never be chosen, as if they were not declared.
// Nothing else in the headers sees `half` (every other use is under
// _AP_ENABLE_HALF_ or #if 0). The conversion is declared so that compilers
// which check non-dependent template code early accept `bool b = val;` in
// ap_bit_ref; it is never defined, so a use would fail at link time.
#pragma once

struct half {
    operator float() const;  // NOLINT(google-explicit-constructor): declared only
};
