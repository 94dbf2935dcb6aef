#include "OffscreenContext.h"

#include <EGL/egl.h>
#include <GL/gl.h>
#include <locus/common/Error.h>

#include <map>
#include <memory>
#include <string>
#include <utility>

namespace locus::detail
{
namespace
{
/// CFBORender with access to its EGL handles.
class EglFbo : public mrpt::opengl::CFBORender
{
   public:
    EglFbo(int w, int h) : CFBORender(static_cast<unsigned>(w), static_cast<unsigned>(h)) {}
    bool makeCurrent()
    {
        return eglMakeCurrent(static_cast<EGLDisplay>(m_eglDpy), static_cast<EGLSurface>(m_eglSurf),
                              static_cast<EGLSurface>(m_eglSurf),
                              static_cast<EGLContext>(m_eglContext)) == EGL_TRUE;
    }
    void release()
    {
        eglMakeCurrent(static_cast<EGLDisplay>(m_eglDpy), EGL_NO_SURFACE, EGL_NO_SURFACE,
                       EGL_NO_CONTEXT);
    }
};

struct Registry
{
    std::mutex mtx;
    std::map<std::pair<int, int>, std::pair<int, EglFbo*>> bySize;
};

Registry& registry()
{
    // Never destroyed on purpose (see the header): contexts live until the process exits.
    static Registry* r = new Registry();
    return *r;
}

std::string firstLine(const std::string& s)
{
    return s.substr(0, s.find('\n'));
}
}  // namespace

ScopedRenderContext::ScopedRenderContext(int width, int height) : lock_(registry().mtx)
{
    auto& reg = registry();
    auto it = reg.bySize.find({width, height});
    if (it == reg.bySize.end())
    {
        EglFbo* f = nullptr;
        try
        {
            f = new EglFbo(width, height);
        }
        catch (const std::exception& e)
        {
            throw Error(
                "off-screen rendering: cannot create an OpenGL (EGL) context; on Debian install "
                "libegl-mesa0 and libgl1-mesa-dri (" +
                firstLine(e.what()) + ")");
        }
        it = reg.bySize
                 .emplace(std::make_pair(width, height),
                          std::make_pair(static_cast<int>(reg.bySize.size()), f))
                 .first;
    }
    auto* f = it->second.second;
    if (!f->makeCurrent())
        throw Error("off-screen rendering: cannot make the EGL context current (EGL error " +
                    std::to_string(eglGetError()) + ")");
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    fbo_ = f;
    id_ = it->second.first;
}

ScopedRenderContext::~ScopedRenderContext()
{
    if (fbo_) static_cast<EglFbo*>(fbo_)->release();
}

mrpt::opengl::CFBORender& ScopedRenderContext::renderer()
{
    return *fbo_;
}

}  // namespace locus::detail
