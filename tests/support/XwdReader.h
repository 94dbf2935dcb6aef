#pragma once
// X Window Dump reader for the tests that screenshot a live window (xwd under xvfb-run).
#include <mrpt/img/CImage.h>

#include <string>

namespace locus::test
{
/// Reads an X Window Dump (the output of `xwd`, e.g. `xwd -root -silent -out shot.xwd`):
/// TrueColor/DirectColor ZPixmap images of 16, 24 or 32 bits per pixel, either byte order. Throws
/// locus::Error naming the file for a missing, truncated or unsupported file.
mrpt::img::CImage readXwd(const std::string& path);

}  // namespace locus::test
