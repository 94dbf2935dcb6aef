#pragma once
#include <mrpt/img/CImage.h>

#include <string>

namespace locus
{
/// Writes an image (PNG by the .png extension); throws locus::Error naming the path on failure.
void saveImage(const mrpt::img::CImage& img, const std::string& path);

}  // namespace locus
