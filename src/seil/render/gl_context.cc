#include "seil/render/gl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>
#include <dlfcn.h>

#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "seil/core/error.h"

namespace seil::render {
namespace {

constexpr int kOsmesaBufferSide = 16;  // MuJoCo renders into its own framebuffer object

// The platform library entry points, resolved with dlsym from a library opened RTLD_LOCAL.
struct EglApi {
  decltype(&::eglGetProcAddress) GetProcAddress = nullptr;
  decltype(&::eglQueryString) QueryString = nullptr;
  decltype(&::eglGetError) GetError = nullptr;
  decltype(&::eglGetDisplay) GetDisplay = nullptr;
  decltype(&::eglInitialize) Initialize = nullptr;
  decltype(&::eglTerminate) Terminate = nullptr;
  decltype(&::eglChooseConfig) ChooseConfig = nullptr;
  decltype(&::eglBindAPI) BindAPI = nullptr;
  decltype(&::eglCreateContext) CreateContext = nullptr;
  decltype(&::eglDestroyContext) DestroyContext = nullptr;
  decltype(&::eglMakeCurrent) MakeCurrent = nullptr;
  decltype(&::eglGetCurrentContext) GetCurrentContext = nullptr;
  PFNEGLGETPLATFORMDISPLAYEXTPROC GetPlatformDisplayEXT = nullptr;  // optional
  PFNEGLQUERYDEVICESEXTPROC QueryDevicesEXT = nullptr;              // optional

  EGLDisplay display = EGL_NO_DISPLAY;
  EGLConfig config = nullptr;
};

struct OsmesaApi {
  decltype(&::OSMesaCreateContextExt) CreateContextExt = nullptr;
  decltype(&::OSMesaCreateContextAttribs) CreateContextAttribs = nullptr;  // optional
  decltype(&::OSMesaDestroyContext) DestroyContext = nullptr;
  decltype(&::OSMesaMakeCurrent) MakeCurrent = nullptr;
  decltype(&::OSMesaGetCurrentContext) GetCurrentContext = nullptr;
};

// The backend this process uses, chosen by the first GlContext and never released: the EGL
// display and the libraries stay loaded until exit, because MuJoCo keeps the GL function
// pointers it resolved through them.
struct Platform {
  GlBackend backend = GlBackend::kEgl;
  EglApi egl;
  OsmesaApi osmesa;
};

template <typename Fn>
bool resolve(void* library, const char* name, Fn& fn) {
  fn = reinterpret_cast<Fn>(dlsym(library, name));
  return fn != nullptr;
}

void* open_first(std::initializer_list<const char*> names, int flags, std::string& opened) {
  for (const char* name : names) {
    if (void* library = dlopen(name, flags)) {
      opened = name;
      return library;
    }
  }
  return nullptr;
}

bool has_extension(const char* extensions, const char* name) {
  if (extensions == nullptr) return false;
  const std::size_t length = std::strlen(name);
  for (const char* p = extensions; (p = std::strstr(p, name)) != nullptr; p += length) {
    const bool starts = p == extensions || p[-1] == ' ';
    const bool ends = p[length] == '\0' || p[length] == ' ';
    if (starts && ends) return true;
  }
  return false;
}

std::string egl_error_name(EGLint code) {
  switch (code) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE:
      return "EGL_BAD_SURFACE";
    default:
      return "EGL error " + std::to_string(code);
  }
}

// ---- EGL ------------------------------------------------------------------------------------

bool load_egl(EglApi& egl, std::string& why) {
  std::string opened;
  void* library = open_first({"libEGL.so.1", "libEGL.so"}, RTLD_NOW | RTLD_LOCAL, opened);
  if (library == nullptr) {
    why = "cannot load libEGL.so.1";
    return false;
  }
  const bool ok =
      resolve(library, "eglGetProcAddress", egl.GetProcAddress) &&
      resolve(library, "eglQueryString", egl.QueryString) && resolve(library, "eglGetError", egl.GetError) &&
      resolve(library, "eglGetDisplay", egl.GetDisplay) && resolve(library, "eglInitialize", egl.Initialize) &&
      resolve(library, "eglTerminate", egl.Terminate) && resolve(library, "eglChooseConfig", egl.ChooseConfig) &&
      resolve(library, "eglBindAPI", egl.BindAPI) && resolve(library, "eglCreateContext", egl.CreateContext) &&
      resolve(library, "eglDestroyContext", egl.DestroyContext) &&
      resolve(library, "eglMakeCurrent", egl.MakeCurrent) &&
      resolve(library, "eglGetCurrentContext", egl.GetCurrentContext);
  if (!ok) {
    why = opened + " lacks an EGL 1.4 function";
    return false;
  }
  // Client extensions; a null string means EGL 1.4 without EGL_EXT_client_extensions.
  const char* client = egl.QueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (has_extension(client, "EGL_EXT_platform_base")) {
    egl.GetPlatformDisplayEXT =
        reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(egl.GetProcAddress("eglGetPlatformDisplayEXT"));
  }
  if (has_extension(client, "EGL_EXT_device_enumeration") || has_extension(client, "EGL_EXT_device_base")) {
    egl.QueryDevicesEXT = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(egl.GetProcAddress("eglQueryDevicesEXT"));
  }
  return true;
}

// Candidate displays, best first: Mesa's surfaceless platform needs neither a window system nor
// a device node; a device display is how NVIDIA's driver renders headless.
std::vector<std::pair<std::string, EGLDisplay>> egl_displays(const EglApi& egl) {
  std::vector<std::pair<std::string, EGLDisplay>> displays;
  const char* client = egl.QueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (egl.GetPlatformDisplayEXT != nullptr && has_extension(client, "EGL_MESA_platform_surfaceless")) {
    displays.emplace_back("surfaceless",
                          egl.GetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr));
  }
  if (egl.GetPlatformDisplayEXT != nullptr && egl.QueryDevicesEXT != nullptr &&
      has_extension(client, "EGL_EXT_platform_device")) {
    EGLDeviceEXT device = nullptr;
    EGLint count = 0;
    if (egl.QueryDevicesEXT(1, &device, &count) && count > 0) {
      displays.emplace_back("device", egl.GetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, device, nullptr));
    }
  }
  displays.emplace_back("default", egl.GetDisplay(EGL_DEFAULT_DISPLAY));
  return displays;
}

bool choose_egl_config(const EglApi& egl, EGLDisplay display, EGLConfig& config) {
  // Pbuffer-capable first; some surfaceless drivers only advertise configs without surface
  // types, which an EGL_SURFACE_TYPE of 0 (no required bits) matches.
  for (EGLint surface_type : {EGL_PBUFFER_BIT, 0}) {
    const EGLint attributes[] = {EGL_SURFACE_TYPE,
                                 surface_type,
                                 EGL_RENDERABLE_TYPE,
                                 EGL_OPENGL_BIT,
                                 EGL_RED_SIZE,
                                 8,
                                 EGL_GREEN_SIZE,
                                 8,
                                 EGL_BLUE_SIZE,
                                 8,
                                 EGL_DEPTH_SIZE,
                                 24,
                                 EGL_NONE};
    EGLint count = 0;
    if (egl.ChooseConfig(display, attributes, &config, 1, &count) && count > 0) return true;
  }
  return false;
}

EGLContext create_egl_context(const EglApi& egl, EGLDisplay display, EGLConfig config) {
  // The API binding is per thread; set it wherever a context is created or made current.
  if (!egl.BindAPI(EGL_OPENGL_API)) return EGL_NO_CONTEXT;
  return egl.CreateContext(display, config, EGL_NO_CONTEXT, nullptr);
}

// Finds a display where a desktop-GL context can be created and made current without a surface.
bool init_egl_display(EglApi& egl, std::string& why) {
  std::string failures;
  for (const auto& [name, display] : egl_displays(egl)) {
    std::string failure;
    EGLint major = 0, minor = 0;
    if (display == EGL_NO_DISPLAY) {
      failure = "no display";
    } else if (!egl.Initialize(display, &major, &minor)) {
      failure = "eglInitialize: " + egl_error_name(egl.GetError());
    } else if (!choose_egl_config(egl, display, egl.config)) {
      failure = "no 8-bit RGB + 24-bit depth desktop-GL config";
    } else {
      EGLContext probe = create_egl_context(egl, display, egl.config);
      if (probe == EGL_NO_CONTEXT) {
        failure = "eglCreateContext: " + egl_error_name(egl.GetError());
      } else if (!egl.MakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, probe)) {
        failure = "surfaceless eglMakeCurrent: " + egl_error_name(egl.GetError());
      } else {
        egl.MakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        egl.DestroyContext(display, probe);
        egl.display = display;
        return true;
      }
      if (probe != EGL_NO_CONTEXT) egl.DestroyContext(display, probe);
    }
    if (display != EGL_NO_DISPLAY) egl.Terminate(display);
    failures += (failures.empty() ? "" : ", ") + name + " display: " + failure;
  }
  why = failures;
  return false;
}

// MuJoCo looks for eglGetProcAddress among the globally visible symbols first; promoting the
// already-loaded libEGL to RTLD_GLOBAL makes sure it finds this backend's and no other.
bool publish_egl() { return dlopen("libEGL.so.1", RTLD_NOW | RTLD_NOLOAD | RTLD_GLOBAL) != nullptr; }

// ---- OSMesa ---------------------------------------------------------------------------------

OSMesaContext create_osmesa_context(const OsmesaApi& osmesa) {
  if (osmesa.CreateContextAttribs != nullptr) {
    const int attributes[] = {OSMESA_FORMAT,
                              OSMESA_RGBA,
                              OSMESA_DEPTH_BITS,
                              24,
                              OSMESA_STENCIL_BITS,
                              8,
                              OSMESA_PROFILE,
                              OSMESA_COMPAT_PROFILE,
                              0};
    if (OSMesaContext context = osmesa.CreateContextAttribs(attributes, nullptr)) return context;
  }
  return osmesa.CreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
}

bool load_osmesa(OsmesaApi& osmesa, std::string& why) {
  // RTLD_GLOBAL: MuJoCo then finds OSMesaGetProcAddress (and, libEGL being RTLD_LOCAL, no
  // eglGetProcAddress) when it resolves its GL functions.
  std::string opened;
  void* library = open_first({"libOSMesa.so.8", "libOSMesa.so.6", "libOSMesa.so"}, RTLD_NOW | RTLD_GLOBAL, opened);
  if (library == nullptr) {
    why = "cannot load libOSMesa.so.8";
    return false;
  }
  if (!resolve(library, "OSMesaCreateContextExt", osmesa.CreateContextExt) ||
      !resolve(library, "OSMesaDestroyContext", osmesa.DestroyContext) ||
      !resolve(library, "OSMesaMakeCurrent", osmesa.MakeCurrent) ||
      !resolve(library, "OSMesaGetCurrentContext", osmesa.GetCurrentContext)) {
    why = opened + " lacks an OSMesa function";
    return false;
  }
  resolve(library, "OSMesaCreateContextAttribs", osmesa.CreateContextAttribs);
  OSMesaContext probe = create_osmesa_context(osmesa);
  if (probe == nullptr) {
    why = "OSMesaCreateContext failed";
    return false;
  }
  osmesa.DestroyContext(probe);
  return true;
}

// ---- choosing the backend -------------------------------------------------------------------

bool try_egl(Platform& platform, std::string& why) {
  if (!load_egl(platform.egl, why) || !init_egl_display(platform.egl, why)) return false;
  if (!publish_egl()) {
    why = "cannot make libEGL's symbols visible to MuJoCo";
    return false;
  }
  platform.backend = GlBackend::kEgl;
  return true;
}

bool try_osmesa(Platform& platform, std::string& why) {
  // MuJoCo would resolve GL through a globally visible libEGL even with an OSMesa context
  // current, which draws nothing; that happens when the program itself links libEGL.
  if (dlsym(RTLD_DEFAULT, "eglGetProcAddress") != nullptr) {
    why = "libEGL is linked into this program, so MuJoCo would load GL through it; use SEIL_GL=egl";
    return false;
  }
  if (!load_osmesa(platform.osmesa, why)) return false;
  platform.backend = GlBackend::kOsmesa;
  return true;
}

std::unique_ptr<Platform> choose_platform() {
  const char* forced = std::getenv("SEIL_GL");
  const std::string choice = forced != nullptr ? forced : "";
  if (!choice.empty() && choice != "egl" && choice != "osmesa") {
    throw Error("SEIL_GL must be 'egl' or 'osmesa', not '" + choice + "'");
  }
  auto platform = std::make_unique<Platform>();
  std::string egl_why, osmesa_why;
  if (choice != "osmesa" && try_egl(*platform, egl_why)) return platform;
  if (choice != "egl" && try_osmesa(*platform, osmesa_why)) return platform;
  if (choice == "egl") throw Error("no headless OpenGL (SEIL_GL=egl): EGL: " + egl_why);
  if (choice == "osmesa") throw Error("no headless OpenGL (SEIL_GL=osmesa): OSMesa: " + osmesa_why);
  throw Error("no headless OpenGL: EGL: " + egl_why + "; OSMesa: " + osmesa_why);
}

// The process's platform; the first call chooses it. A failure is remembered too: a retry
// would find the same libraries, and a half-loaded attempt must not be repeated.
Platform& platform() {
  static std::mutex mutex;
  static std::unique_ptr<Platform> chosen;
  static std::string failure;
  std::lock_guard<std::mutex> lock(mutex);
  if (chosen == nullptr) {
    if (!failure.empty()) throw Error(failure);
    try {
      chosen = choose_platform();
    } catch (const Error& e) {
      failure = e.what();
      throw;
    }
  }
  return *chosen;
}

}  // namespace

const char* gl_backend_name(GlBackend backend) { return backend == GlBackend::kEgl ? "egl" : "osmesa"; }

GlContext::GlContext() {
  Platform& p = platform();
  backend_ = p.backend;
  if (backend_ == GlBackend::kEgl) {
    context_ = create_egl_context(p.egl, p.egl.display, p.egl.config);
    if (context_ == EGL_NO_CONTEXT) {
      throw Error(std::string("cannot create an EGL context: ") + egl_error_name(p.egl.GetError()));
    }
  } else {
    context_ = create_osmesa_context(p.osmesa);
    if (context_ == nullptr) throw Error("cannot create an OSMesa context");
    osmesa_buffer_.assign(kOsmesaBufferSide * kOsmesaBufferSide * 4, 0);
  }
  try {
    make_current();
  } catch (...) {
    release();  // the constructor did not finish, so the destructor will not run
    throw;
  }
}

GlContext::~GlContext() { release(); }

void GlContext::release() noexcept {
  if (context_ == nullptr) return;
  Platform& p = platform();
  if (backend_ == GlBackend::kEgl) {
    if (p.egl.GetCurrentContext() == context_) {
      p.egl.MakeCurrent(p.egl.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    }
    p.egl.DestroyContext(p.egl.display, context_);
  } else {
    // Unbinding first keeps Mesa from holding a dangling current context.
    if (p.osmesa.GetCurrentContext() == context_) p.osmesa.MakeCurrent(nullptr, nullptr, 0, 0, 0);
    p.osmesa.DestroyContext(static_cast<OSMesaContext>(context_));
  }
  context_ = nullptr;
}

void GlContext::make_current() {
  Platform& p = platform();
  if (backend_ == GlBackend::kEgl) {
    if (!p.egl.BindAPI(EGL_OPENGL_API) || !p.egl.MakeCurrent(p.egl.display, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
      throw Error(std::string("cannot make the EGL context current: ") + egl_error_name(p.egl.GetError()));
    }
  } else if (!p.osmesa.MakeCurrent(static_cast<OSMesaContext>(context_), osmesa_buffer_.data(), GL_UNSIGNED_BYTE,
                                   kOsmesaBufferSide, kOsmesaBufferSide)) {
    throw Error("cannot make the OSMesa context current");
  }
}

}  // namespace seil::render
