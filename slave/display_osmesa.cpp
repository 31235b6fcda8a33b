// OSMesa back end: Mesa's off-screen library renders into a client RGBA8 buffer that is
// framebuffer 0 of every context (single-buffered: the program draws to GL_FRONT). libOSMesa
// is opened with dlopen(RTLD_LOCAL): it exports every gl* symbol itself, and linking it
// would let those capture direct GL calls meant for another back end's library.
#include "slave/display_gl.h"  // first: its GL_GLEXT_PROTOTYPES must precede any GL header

#include <GL/osmesa.h>
#include <dlfcn.h>

#include <map>

namespace glcave::slave::detail {

namespace {

struct OsmesaLibrary {
  void* handle = nullptr;
  decltype(&::OSMesaCreateContextAttribs) CreateContextAttribs = nullptr;
  decltype(&::OSMesaDestroyContext) DestroyContext = nullptr;
  decltype(&::OSMesaMakeCurrent) MakeCurrent = nullptr;
  decltype(&::OSMesaGetProcAddress) GetProcAddress = nullptr;
  decltype(&::OSMesaPixelStore) PixelStore = nullptr;

  // Loaded once per process and kept (unloading Mesa while contexts may linger is unsafe).
  static const OsmesaLibrary* get(std::string* error) {
    static OsmesaLibrary lib;
    static std::string load_error = lib.load();
    if (!load_error.empty()) {
      *error = load_error;
      return nullptr;
    }
    return &lib;
  }

 private:
  std::string load() {
    for (const char* soname : {"libOSMesa.so.8", "libOSMesa.so.6", "libOSMesa.so"}) {
      handle = dlopen(soname, RTLD_NOW | RTLD_LOCAL);
      if (handle) break;
    }
    if (!handle) return std::string("osmesa: cannot load libOSMesa (") + dlerror() + ")";
#define SYM(field, name)                                           \
  field = reinterpret_cast<decltype(field)>(dlsym(handle, #name)); \
  if (!field) return "osmesa: libOSMesa lacks " #name " (Mesa 11.2 or later needed)";
    SYM(CreateContextAttribs, OSMesaCreateContextAttribs)
    SYM(DestroyContext, OSMesaDestroyContext)
    SYM(MakeCurrent, OSMesaMakeCurrent)
    SYM(GetProcAddress, OSMesaGetProcAddress)
    SYM(PixelStore, OSMesaPixelStore)
#undef SYM
    return "";
  }
};

class OsmesaDisplay final : public Display {
 public:
  ~OsmesaDisplay() override {
    if (current_ >= 0) lib_->MakeCurrent(nullptr, nullptr, 0, 0, 0);
    for (auto& [id, c] : contexts_) lib_->DestroyContext(c.context);
  }

  static std::unique_ptr<Display> create(const DisplayConfig& config, std::string* error) {
    if (config.gles_version != 0) {
      *error = "osmesa: GLES contexts are not supported (gles_version " +
               std::to_string(config.gles_version) + "); use the egl back end";
      return nullptr;
    }
    const OsmesaLibrary* lib = OsmesaLibrary::get(error);
    if (!lib) return nullptr;
    std::unique_ptr<OsmesaDisplay> d(new OsmesaDisplay(lib, config.width, config.height));
    if (d->createContext(-1) != 0 || !d->makeCurrent(0)) {
      *error = d->lastError();
      return nullptr;
    }
    return d;
  }

  const char* name() const override { return "osmesa"; }

  void* getProcAddress(const char* proc) override {
    return reinterpret_cast<void*>(lib_->GetProcAddress(proc));
  }

  int createContext(int share) override {
    OSMesaContext share_context = nullptr;
    if (share >= 0) {
      auto it = contexts_.find(share);
      if (it == contexts_.end())
        return fail("osmesa: createContext: no context " + std::to_string(share) +
                    " to share with"),
               -1;
      share_context = it->second.context;
    }
    // No version: the highest compatibility profile Mesa offers (fixed function included).
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           24,
                           OSMESA_STENCIL_BITS,
                           8,
                           OSMESA_PROFILE,
                           OSMESA_COMPAT_PROFILE,
                           0};
    OSMesaContext c = lib_->CreateContextAttribs(attribs, share_context);
    if (!c)
      return fail(
                 "osmesa: OSMesaCreateContextAttribs failed (compatibility profile, RGBA8, "
                 "depth 24, stencil 8)"),
             -1;
    int id = next_id_++;
    contexts_[id].context = c;
    return id;
  }

  bool makeCurrent(int context) override {
    auto it = contexts_.find(context);
    if (it == contexts_.end())
      return fail("osmesa: makeCurrent: no context " + std::to_string(context));
    if (!lib_->MakeCurrent(it->second.context, buffer_.data(), GL_UNSIGNED_BYTE, width_, height_))
      return fail("osmesa: OSMesaMakeCurrent(context " + std::to_string(context) + ", " +
                  std::to_string(width_) + "x" + std::to_string(height_) + ") failed");
    current_ = context;
    Context& c = it->second;
    if (!c.initialised) {
      if (!gl_loaded_) {
        std::string missing;
        if (!gl_.load([this](const char* p) { return getProcAddress(p); }, &missing))
          return fail("osmesa: OSMesaGetProcAddress(" + missing + ") returned nothing");
        gl_loaded_ = true;
      }
      lib_->PixelStore(OSMESA_Y_UP, 1);  // buffer row 0 is the bottom, as glReadPixels has it
      c.version = currentGlVersion(gl_);
      c.initialised = true;  // OSMesa sets the first viewport to the buffer size itself
    }
    return true;
  }

  void destroyContext(int context) override {
    auto it = contexts_.find(context);
    if (context == 0 || it == contexts_.end()) return;
    if (current_ == context) {
      lib_->MakeCurrent(nullptr, nullptr, 0, 0, 0);
      current_ = -1;
    }
    lib_->DestroyContext(it->second.context);
    contexts_.erase(it);
  }

  unsigned defaultFramebuffer() const override { return 0; }

  bool resize(int width, int height) override {
    if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
      return fail("osmesa: resize to " + std::to_string(width) + "x" + std::to_string(height) +
                  " is out of range");
    if (current_ < 0) return fail("osmesa: resize needs a current context");
    std::vector<uint8_t> fresh(size_t(width) * size_t(height) * 4);
    if (!lib_->MakeCurrent(contexts_.at(current_).context, fresh.data(), GL_UNSIGNED_BYTE, width,
                           height))
      return fail("osmesa: OSMesaMakeCurrent on the resized " + std::to_string(width) + "x" +
                  std::to_string(height) + " buffer failed");
    // Other contexts still point at the old buffer until their next makeCurrent, which
    // passes the new one; none of them renders before that.
    buffer_.swap(fresh);
    width_ = width;
    height_ = height;
    return true;
  }

  int width() const override { return width_; }
  int height() const override { return height_; }

  Image readFrame() override {
    auto it = contexts_.find(current_);
    if (it == contexts_.end()) return {};
    return readFramebuffer0(gl_, it->second.version, 0, width_, height_);
  }

  void swap() override {
    if (current_ >= 0) gl_.glFinish();
  }

 private:
  struct Context {
    OSMesaContext context = nullptr;
    bool initialised = false;
    GlVersion version;
  };

  OsmesaDisplay(const OsmesaLibrary* lib, int width, int height)
      : lib_(lib), width_(width), height_(height), buffer_(size_t(width) * size_t(height) * 4) {}

  bool fail(const std::string& message) {
    last_error_ = message;
    return false;
  }

  const OsmesaLibrary* lib_;
  int width_, height_;
  std::vector<uint8_t> buffer_;
  std::map<int, Context> contexts_;
  int next_id_ = 0;
  int current_ = -1;
  GlFunctions gl_;
  bool gl_loaded_ = false;
};

}  // namespace

std::unique_ptr<Display> createOsmesaDisplay(const DisplayConfig& config, std::string* error) {
  return OsmesaDisplay::create(config, error);
}

}  // namespace glcave::slave::detail
