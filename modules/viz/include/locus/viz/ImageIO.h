#pragma once
#include <mrpt/img/CImage.h>

#include <string>

namespace locus
{
/// Writes an image (PNG by the .png extension); throws locus::Error naming the path on failure.
void saveImage(const mrpt::img::CImage& img, const std::string& path);

/// Reads an X Window Dump (the output of `xwd`, e.g. `xwd -root -silent -out shot.xwd`):
/// TrueColor/DirectColor ZPixmap images of 16, 24 or 32 bits per pixel, either byte order. Throws
/// locus::Error naming the file for a missing, truncated or unsupported file.
mrpt::img::CImage readXwd(const std::string& path);

}  // namespace locus
