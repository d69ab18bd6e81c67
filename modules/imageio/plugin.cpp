// libnytr_imageio.so: the one place nytr calls OpenImageIO and GDAL (imageio.h says why). It
// depends on nothing of nytr's, so that it holds no second copy of any nytr state.
#include <OpenImageIO/imagecache.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/texture.h>
#include <cpl_conv.h>
#include <cpl_error.h>
#include <fcntl.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>

#include "imageio/imageio.h"

namespace nytr::imageio {
namespace {

// Empty when `path` is a regular file; otherwise why it is not read (a FIFO would block
// OpenImageIO for ever, /dev/zero or a directory never give an image).
std::string not_regular_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::strerror(errno);
  if (S_ISREG(st.st_mode)) return {};
  if (S_ISDIR(st.st_mode)) return "is a directory, not a regular file";
  if (S_ISFIFO(st.st_mode)) return "is a FIFO (named pipe), not a regular file";
  return "is a device or socket, not a regular file";
}

// Decodes every scanline (or tile) once: a truncated or corrupt file fails here, when the scene is
// loaded, not as black texels during the render. Memory: one row or tile row.
// OpenImageIO's messages may span lines (a codec's text, then the plugin's): one line for ours.
std::string one_line(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  for (size_t p; (p = text.find('\n')) != std::string::npos;) text.replace(p, 1, "; ");
  return text;
}

// A texture's pixels with every negative or non-finite value set to 0 (its spec as the file's, in
// float, one untiled level): what the texture system reads instead of the file when the file has
// such texels. Kept by the name the system knows it by (clamped_name), for the process's life.
struct ClampedImage {
  OIIO::ImageSpec spec;
  std::vector<float> pixels;
};
std::mutex clamped_mutex;
std::map<std::string, std::shared_ptr<const ClampedImage>>& clamped_images() {
  static auto* images = new std::map<std::string, std::shared_ptr<const ClampedImage>>;
  return *images;
}
std::string clamped_name(const std::string& path) { return path + "#nytr-clamped"; }

// The ImageInput the texture system opens for clamped_name(path): it serves the ClampedImage.
class ClampedInput final : public OIIO::ImageInput {
 public:
  const char* format_name() const override { return "nytr-clamped"; }
  bool open(const std::string& name, OIIO::ImageSpec& newspec) override {
    std::lock_guard<std::mutex> lock(clamped_mutex);
    auto it = clamped_images().find(name);
    if (it == clamped_images().end()) return false;
    image_ = it->second;
    m_spec = image_->spec;
    newspec = m_spec;
    return true;
  }
  bool close() override {
    image_.reset();
    return true;
  }
  bool read_native_scanline(int subimage, int miplevel, int y, int z, void* data) override {
    if (!image_ || subimage != 0 || miplevel != 0 || z != m_spec.z || y < m_spec.y || y >= m_spec.y + m_spec.height)
      return false;
    const size_t row = size_t(m_spec.width) * size_t(m_spec.nchannels);
    std::memcpy(data, &image_->pixels[size_t(y - m_spec.y) * row], row * sizeof(float));
    return true;
  }

 private:
  std::shared_ptr<const ClampedImage> image_;
};
OIIO::ImageInput* create_clamped_input() { return new ClampedInput; }

bool bad_value(float v) { return !(v >= 0.f) || !std::isfinite(v); }

bool decodes_completely_noisy(const std::string& path, std::string* error, uint64_t* bad_texels);
bool decode_rows(const std::string& path, std::string* error, uint64_t* bad_texels,
                 std::unique_ptr<OIIO::ImageInput>& in);

// Codec libraries print to stderr themselves (libpng's "libpng error: IDAT: ..." before OpenImageIO
// sees the error): their text is kept off the terminal while the file is decoded, and the message
// comes back through `error` instead. OpenImageIO's own unretrieved errors are not printed at exit.
template <class Decode>
bool quietly(const Decode& decode, std::string* error);

// Counts the texels with a negative or non-finite value in `bad_texels`.
bool decodes_completely(const std::string& path, std::string* error, uint64_t* bad_texels) {
  return quietly([&] { return decodes_completely_noisy(path, error, bad_texels); }, error);
}

// Runs decode() with the codecs' own stderr text kept off the terminal; `error` comes back on one line.
template <class Decode>
bool quietly(const Decode& decode, std::string* error) {
  static std::once_flag once;
  std::call_once(once, [] {
    OIIO::attribute("oiio:print_uncaught_errors", 0);
    OIIO::attribute("imagebuf:print_uncaught_errors", 0);
  });
  static std::mutex stderr_mutex;
  std::lock_guard<std::mutex> lock(stderr_mutex);
  std::fflush(stderr);
  int saved = ::dup(2);
  int null_fd = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
  if (saved >= 0 && null_fd >= 0) ::dup2(null_fd, 2);
  bool ok = decode();
  std::fflush(stderr);
  if (saved >= 0) {
    ::dup2(saved, 2);
    ::close(saved);
  }
  if (null_fd >= 0) ::close(null_fd);
  (void)OIIO::geterror();  // clear the global error, if any
  *error = one_line(*error);
  return ok;
}

bool decodes_completely_noisy(const std::string& path, std::string* error, uint64_t* bad_texels) {
  std::unique_ptr<OIIO::ImageInput> in;
  bool ok = decode_rows(path, error, bad_texels, in);
  if (in) {  // closed and its errors taken here, inside the quiet window, not at exit
    in->close();
    (void)in->geterror();
    in.reset();
  }
  return ok;
}

bool decode_rows(const std::string& path, std::string* error, uint64_t* bad_texels,
                 std::unique_ptr<OIIO::ImageInput>& in) {
  *bad_texels = 0;
  in = OIIO::ImageInput::open(path);
  if (!in) {
    *error = OIIO::geterror();
    return false;
  }
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) {
    *error = "unusable size";
    return false;
  }
  const int rows = spec.tile_width > 0 ? std::max(spec.tile_height, 1) : 1;
  std::vector<float> buf(size_t(spec.width) * size_t(spec.nchannels) * size_t(rows) * size_t(std::max(spec.depth, 1)));
  for (int y = spec.y; y < spec.y + spec.height; y += rows) {
    const int y1 = std::min(y + rows, spec.y + spec.height);
    bool ok = spec.tile_width > 0
                  ? in->read_tiles(0, 0, spec.x, spec.x + spec.width, y, y1, spec.z, spec.z + std::max(spec.depth, 1),
                                   0, spec.nchannels, OIIO::TypeDesc::FLOAT, buf.data())
                  : in->read_scanlines(0, 0, y, y1, spec.z, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, buf.data());
    if (!ok) {
      *error = "cannot decode row " + std::to_string(y - spec.y) + " (truncated or corrupt): " + in->geterror();
      return false;
    }
    const size_t texels = size_t(spec.width) * size_t(y1 - y) * size_t(std::max(spec.depth, 1));
    for (size_t t = 0; t < texels; ++t)
      *bad_texels += std::any_of(&buf[t * size_t(spec.nchannels)], &buf[(t + 1) * size_t(spec.nchannels)], bad_value);
  }
  return true;
}

bool load_clamped(const std::string& path, const std::string& name, std::string* error);

// Reads `path` whole (once per process), sets its negative and non-finite values to 0 and
// registers the result under clamped_name(path) with `ts`'s cache.
bool add_clamped(OIIO::TextureSystem* ts, const std::string& path, std::string* error) {
  const std::string name = clamped_name(path);
  bool loaded;
  {
    std::lock_guard<std::mutex> lock(clamped_mutex);
    loaded = clamped_images().count(name) > 0;
  }
  if (!loaded && !load_clamped(path, name, error)) return false;
  if (!ts->imagecache()->add_file(OIIO::ustring(name), create_clamped_input)) {
    *error = one_line(ts->geterror());
    return false;
  }
  return true;
}

bool load_clamped(const std::string& path, const std::string& name, std::string* error) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    *error = one_line(OIIO::geterror());
    return false;
  }
  auto image = std::make_shared<ClampedImage>();
  image->spec = in->spec();
  OIIO::ImageSpec& spec = image->spec;
  const int64_t values = int64_t(spec.width) * spec.height * std::max(spec.depth, 1) * spec.nchannels;
  if (values > (int64_t(1) << 28)) {
    *error = "has negative or non-finite texels, and is too large (" + std::to_string(values) +
             " values) to be corrected in memory";
    return false;
  }
  image->pixels.resize(size_t(values));
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image->pixels.data())) {
    *error = one_line(in->geterror());
    return false;
  }
  in->close();
  for (float& v : image->pixels)
    if (bad_value(v)) v = 0.f;
  spec.set_format(OIIO::TypeDesc::FLOAT);
  spec.channelformats.clear();
  spec.tile_width = spec.tile_height = spec.tile_depth = 0;
  spec.depth = 1;
  {
    std::lock_guard<std::mutex> lock(clamped_mutex);
    clamped_images().emplace(name, std::move(image));
  }
  return true;
}

bool is_float_type(const OIIO::TypeDesc& t) {
  return t.basetype == OIIO::TypeDesc::FLOAT || t.basetype == OIIO::TypeDesc::HALF ||
         t.basetype == OIIO::TypeDesc::DOUBLE;
}

class OiioTextureCache final : public TextureCache {
 public:
  OiioTextureCache() : ts_(OIIO::TextureSystem::create(false)) {
    // Plain (untiled, un-mip-mapped) images work too: OIIO builds their mip levels in memory.
    ts_->attribute("automip", 1);
    ts_->attribute("autotile", 64);
    ts_->attribute("max_memory_MB", 2048.f);
  }
  ~OiioTextureCache() override { OIIO::TextureSystem::destroy(ts_); }

  bool spec(const std::string& path, ImageSpec* out, std::string* error) override {
    if (std::string why = not_regular_file(path); !why.empty()) {
      *error = why;
      return false;
    }
    uint64_t bad = 0;
    if (!decodes_completely(path, error, &bad)) return false;
    OIIO::ImageSpec spec;
    if (!ts_->get_imagespec(OIIO::ustring(path), 0, spec)) {
      *error = one_line(ts_->geterror());
      return false;
    }
    if (bad > 0 && !add_clamped(ts_, path, error)) return false;
    out->clamped_texels = bad;
    out->width = spec.width;
    out->height = spec.height;
    out->channels = spec.nchannels;
    out->is_float = is_float_type(spec.format);
    out->colorspace = spec.get_string_attribute("oiio:ColorSpace");
    return true;
  }
  void* handle(const std::string& path) override {
    bool clamped;
    {
      std::lock_guard<std::mutex> lock(clamped_mutex);
      clamped = clamped_images().count(clamped_name(path)) > 0;
    }
    return ts_->get_texture_handle(OIIO::ustring(clamped ? clamped_name(path) : path));
  }
  bool texture(void* handle, int interpolation, int wrap, float s, float t, float dsdx, float dtdx, float dsdy,
               float dtdy, int channels, float* out) override {
    static constexpr OIIO::TextureOpt::InterpMode kInterp[] = {
        OIIO::TextureOpt::InterpSmartBicubic, OIIO::TextureOpt::InterpBicubic, OIIO::TextureOpt::InterpBilinear,
        OIIO::TextureOpt::InterpClosest};
    static constexpr OIIO::TextureOpt::Wrap kWrap[] = {OIIO::TextureOpt::WrapPeriodic, OIIO::TextureOpt::WrapClamp,
                                                       OIIO::TextureOpt::WrapBlack, OIIO::TextureOpt::WrapMirror};
    OIIO::TextureOpt opt;
    opt.interpmode = kInterp[std::clamp(interpolation, 0, 3)];
    opt.swrap = opt.twrap = kWrap[std::clamp(wrap, 0, 3)];
    return ts_->texture(static_cast<OIIO::TextureSystem::TextureHandle*>(handle), ts_->get_perthread_info(), opt, s, t,
                        dsdx, dtdx, dsdy, dtdy, channels, out);
  }

 private:
  OIIO::TextureSystem* ts_;
};

class Plugin final : public Backend {
 public:
  std::unique_ptr<TextureCache> texture_cache() const override { return std::make_unique<OiioTextureCache>(); }

  bool read(const std::string& path, ImageSpec* out, std::vector<float>* pixels, std::string* error) const override {
    if (std::string why = not_regular_file(path); !why.empty()) {
      *error = why;
      return false;
    }
    return quietly([&] { return read_noisy(path, out, pixels, error); }, error);
  }

  bool read_noisy(const std::string& path, ImageSpec* out, std::vector<float>* pixels, std::string* error) const {
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
      *error = one_line(OIIO::geterror());
      return false;
    }
    const OIIO::ImageSpec& spec = in->spec();
    out->width = spec.width;
    out->height = spec.height;
    out->channels = spec.nchannels;
    out->is_float = is_float_type(spec.format);
    out->colorspace = spec.get_string_attribute("oiio:ColorSpace");
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 ||
        int64_t(spec.width) * spec.height * spec.nchannels > (int64_t(1) << 30)) {
      *error = "unusable size";
      return false;
    }
    pixels->resize(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels->data())) {
      *error = one_line(in->geterror());
      return false;
    }
    return true;
  }

  bool write_geotiff(const std::string& path, int width, int height, const std::array<const uint8_t*, 4>& planes,
                     const std::array<double, 6>& geotransform, const std::string& crs_wkt, const std::string& software,
                     std::string* error) const override {
    static std::once_flag once;
    std::call_once(once, [] { GDALAllRegister(); });
    CPLPushErrorHandler(CPLQuietErrorHandler);
    CPLErrorReset();
    struct Pop {
      ~Pop() { CPLPopErrorHandler(); }
    } pop;
    auto fail = [&](const std::string& what) {
      const char* m = CPLGetLastErrorMsg();
      *error = what + (m && *m ? std::string(": ") + m : std::string());
      return false;
    };
    GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
    if (!drv) return fail("GDAL has no GTiff driver");
    const char* options[] = {"PHOTOMETRIC=RGB", "ALPHA=YES", "COMPRESS=DEFLATE", nullptr};
    std::unique_ptr<GDALDataset> ds(drv->Create(path.c_str(), width, height, 4, GDT_Byte, const_cast<char**>(options)));
    if (!ds) return fail("cannot create the GeoTIFF");
    double gt[6];
    std::copy(geotransform.begin(), geotransform.end(), gt);
    if (ds->SetGeoTransform(gt) != CE_None) return fail("cannot set the geotransform");
    OGRSpatialReference srs;
    if (srs.importFromWkt(crs_wkt.c_str()) != OGRERR_NONE) return fail("the CRS is not valid WKT");
    if (ds->SetSpatialRef(&srs) != CE_None) return fail("cannot set the CRS");
    ds->SetMetadataItem("AREA_OR_POINT", "Area");
    ds->SetMetadataItem("TIFFTAG_SOFTWARE", software.c_str());
    for (int b = 0; b < 4; ++b) {
      GDALRasterBand* band = ds->GetRasterBand(b + 1);
      band->SetColorInterpretation(b == 0   ? GCI_RedBand
                                   : b == 1 ? GCI_GreenBand
                                   : b == 2 ? GCI_BlueBand
                                            : GCI_AlphaBand);
      if (band->RasterIO(GF_Write, 0, 0, width, height, const_cast<uint8_t*>(planes[size_t(b)]), width, height,
                         GDT_Byte, 0, 0) != CE_None)
        return fail("cannot write the pixels");
    }
    ds->FlushCache();
    ds.reset();
    if (CPLGetLastErrorType() == CE_Failure) return fail("cannot write the GeoTIFF");
    return true;
  }
};

}  // namespace
}  // namespace nytr::imageio

extern "C" const nytr::imageio::Backend* nytr_imageio_backend_v1() {
  static const nytr::imageio::Plugin plugin;
  return &plugin;
}
