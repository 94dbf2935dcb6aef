#pragma once
// Process-wide off-screen OpenGL contexts (one mrpt::opengl::CFBORender per image size).
//
// Works around three defects of MRPT 2.5.8's CFBORender (verified here with Mesa EGL):
//  - glReadPixels runs with the default pack alignment of 4 while CImage rows are packed, so any
//    width whose 3 * width is not a multiple of 4 gives sheared rows AND overruns the image buffer
//    (heap corruption). We set GL_PACK_ALIGNMENT to 1.
//  - render calls do not make the renderer's own context current, so with two renderers alive the
//    second one's context is used for both. We make the context current for every render.
//  - the destructor calls eglTerminate() on the display, which is shared by all renderers, so
//    destroying one renderer breaks every other one (and its destructor then throws inside
//    std::terminate). Contexts are therefore created once per size and never destroyed.
#include <mrpt/opengl/CFBORender.h>

#include <mutex>

namespace locus::detail
{
/// Holds the process-wide render lock with the context for a w x h image current on this thread;
/// the context is released again (made non-current) on destruction, so another thread can use it
/// next. Throws locus::Error if no context can be created or made current.
class ScopedRenderContext
{
   public:
    ScopedRenderContext(int width, int height);
    ~ScopedRenderContext();
    ScopedRenderContext(const ScopedRenderContext&) = delete;
    ScopedRenderContext& operator=(const ScopedRenderContext&) = delete;

    mrpt::opengl::CFBORender& renderer();
    /// Identifies the context: OpenGL objects created under one id belong to that context.
    int id() const { return id_; }

   private:
    std::unique_lock<std::mutex> lock_;
    mrpt::opengl::CFBORender* fbo_ = nullptr;
    int id_ = -1;
};

}  // namespace locus::detail
