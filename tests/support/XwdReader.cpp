// X Window Dump reader. Layout (X11 XWDFile.h, file version 7): a header of 25 big-endian CARD32
// fields, the window name (up to header_size), ncolors 12-byte colour entries, then the pixels
// in the byte order the header gives.
#include "XwdReader.h"

#include <locus/common/Error.h>

#include <cstdint>
#include <fstream>
#include <iterator>
#include <vector>

namespace locus::test
{
namespace
{
enum Field
{
    kHeaderSize,
    kFileVersion,
    kPixmapFormat,
    kPixmapDepth,
    kPixmapWidth,
    kPixmapHeight,
    kXOffset,
    kByteOrder,
    kBitmapUnit,
    kBitmapBitOrder,
    kBitmapPad,
    kBitsPerPixel,
    kBytesPerLine,
    kVisualClass,
    kRedMask,
    kGreenMask,
    kBlueMask,
    kBitsPerRgb,
    kColormapEntries,
    kNColors,
    kFieldCount = 25
};

/// Shift and width of a contiguous bit mask.
void maskShape(std::uint32_t mask, int& shift, int& bits)
{
    shift = 0;
    bits = 0;
    if (!mask) return;
    while (!(mask & 1u))
    {
        mask >>= 1;
        shift++;
    }
    while (mask & 1u)
    {
        mask >>= 1;
        bits++;
    }
}

std::uint8_t channel(std::uint32_t pixel, int shift, int bits)
{
    if (bits == 0) return 0;
    const std::uint32_t v = (pixel >> shift) & ((1u << bits) - 1u);
    return static_cast<std::uint8_t>(bits >= 8 ? v >> (bits - 8) : v * 255u / ((1u << bits) - 1u));
}
}  // namespace

mrpt::img::CImage readXwd(const std::string& path)
{
    std::ifstream f(path, std::ios::binary);
    if (!f) throw Error(path + ": cannot open X window dump");
    const std::vector<unsigned char> d((std::istreambuf_iterator<char>(f)), {});
    if (d.size() < kFieldCount * 4) throw Error(path + ": not an X window dump (too short)");
    auto be32 = [&](std::size_t off)
    {
        return std::uint32_t(d[off]) << 24 | std::uint32_t(d[off + 1]) << 16 |
               std::uint32_t(d[off + 2]) << 8 | std::uint32_t(d[off + 3]);
    };
    std::uint32_t h[kFieldCount];
    for (int i = 0; i < kFieldCount; i++) h[i] = be32(4 * i);
    if (h[kFileVersion] != 7 || h[kHeaderSize] < kFieldCount * 4)
        throw Error(path + ": not an X window dump (file version " +
                    std::to_string(h[kFileVersion]) + ", expected 7)");
    if (h[kPixmapFormat] != 2)
        throw Error(path + ": unsupported X window dump (pixmap format " +
                    std::to_string(h[kPixmapFormat]) + ", only ZPixmap = 2)");
    const std::uint32_t bpp = h[kBitsPerPixel];
    if (bpp != 16 && bpp != 24 && bpp != 32)
        throw Error(path + ": unsupported X window dump (" + std::to_string(bpp) +
                    " bits per pixel)");
    if (h[kVisualClass] != 4 && h[kVisualClass] != 5)
        throw Error(path + ": unsupported X window dump (visual class " +
                    std::to_string(h[kVisualClass]) + ", only TrueColor/DirectColor)");
    const std::uint32_t W = h[kPixmapWidth], H = h[kPixmapHeight], stride = h[kBytesPerLine];
    if (W == 0 || H == 0 || W > 32768 || H > 32768 || stride < W * (bpp / 8))
        throw Error(path + ": X window dump with an invalid size");
    const std::size_t dataOff = std::size_t(h[kHeaderSize]) + 12u * h[kNColors];
    if (d.size() < dataOff + std::size_t(stride) * H)
        throw Error(path + ": truncated X window dump (" + std::to_string(d.size()) +
                    " bytes, pixels need " + std::to_string(dataOff + std::size_t(stride) * H) +
                    ")");
    int rs, rb, gs, gb, bs, bb;
    maskShape(h[kRedMask], rs, rb);
    maskShape(h[kGreenMask], gs, gb);
    maskShape(h[kBlueMask], bs, bb);
    const bool msbFirst = h[kByteOrder] == 1;
    const std::uint32_t bytes = bpp / 8;
    mrpt::img::CImage img(W, H, mrpt::img::CH_RGB);
    for (std::uint32_t y = 0; y < H; y++)
    {
        const unsigned char* row = d.data() + dataOff + std::size_t(stride) * y;
        auto* out = img.ptrLine<std::uint8_t>(y);
        for (std::uint32_t x = 0; x < W; x++)
        {
            const unsigned char* p = row + bytes * x;
            std::uint32_t v = 0;
            for (std::uint32_t k = 0; k < bytes; k++)
                v |= std::uint32_t(p[k]) << (8 * (msbFirst ? bytes - 1 - k : k));
            out[3 * x] = channel(v, bs, bb);  // CImage stores BGR
            out[3 * x + 1] = channel(v, gs, gb);
            out[3 * x + 2] = channel(v, rs, rb);
        }
    }
    return img;
}

}  // namespace locus::test
