#pragma once
// A headless OpenGL context (compatibility profile, as MuJoCo's renderer needs) for offscreen
// rendering: EGL first (Mesa's surfaceless platform, then an EGL device, then the default
// display), falling back to OSMesa. SEIL_GL=egl or SEIL_GL=osmesa forces one.
//
// The backend is chosen once per process, when the first context is made, and every later
// context uses it: MuJoCo resolves its GL entry points once per process (mjGladLoadGL), through
// whichever platform library it finds, so mixing backends in one process would break rendering.
// For the same reason the platform libraries are loaded with dlopen, not linked: the unused one
// must stay invisible to MuJoCo's lookup.
#include <vector>

namespace seil::render {

enum class GlBackend { kEgl, kOsmesa };

// "egl" or "osmesa".
const char* gl_backend_name(GlBackend backend);

class GlContext {
 public:
  // Creates a context and makes it current on the calling thread. Throws seil::Error with a
  // one-line reason when no backend works (or SEIL_GL names an unknown or unusable one).
  GlContext();
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  // Makes this context current on the calling thread. Several contexts may exist; whoever
  // renders makes its own current first.
  void make_current();

  GlBackend backend() const { return backend_; }
  const char* backend_name() const { return gl_backend_name(backend_); }

 private:
  void release() noexcept;

  GlBackend backend_;
  void* context_ = nullptr;                   // an EGLContext or an OSMesaContext
  std::vector<unsigned char> osmesa_buffer_;  // OSMesa's default framebuffer (MuJoCo draws to its own)
};

}  // namespace seil::render
