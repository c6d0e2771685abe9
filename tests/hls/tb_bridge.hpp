// The C simulation testbench's way into the project's C++17 code. The testbench
// (zt_core_tb.cpp) is C++14, as Vitis HLS's csim compiles it; the CPU reference
// (lib/, zt::planes_reference) and the renderer (tools/render) are C++17 and
// are reached only through these declarations, which use C++14 types. The
// definitions (tb_bridge.cpp) are compiled as C++17.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <zynqtag/pixel.h>

// zt::planes_reference on a gray frame; the planes come back tightly packed
// (blur: w bytes a line, mag and theta: w values a line).
void zt_tb_reference(const uint8_t* src, int w, int h, std::ptrdiff_t stride,
                     const zt_blur_coefs& k, std::vector<uint8_t>* blur, std::vector<uint16_t>* mag,
                     std::vector<uint16_t>* theta);

#if ZT_TB_RENDER
// A perspective scene from the project's renderer (tools/render, zt_render):
// three tag36h11 tags at oblique poses under a pinhole camera, with an
// illumination gradient and sensor noise; w x h pixels, tightly packed. The
// ids of the tags placed are appended to *ids. Throws if the renderer gives
// another size or a tag is not wholly in view.
std::vector<uint8_t> zt_tb_render(int w, int h, std::vector<int>* ids);
#endif
