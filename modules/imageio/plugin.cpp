// libnytr_imageio.so: the one place nytr calls OpenImageIO and GDAL (imageio.h says why). It
// depends on nothing of nytr's, so that it holds no second copy of any nytr state.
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
#include <cstdio>
#include <cstring>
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

bool decodes_completely_noisy(const std::string& path, std::string* error);
bool decode_rows(const std::string& path, std::string* error, std::unique_ptr<OIIO::ImageInput>& in);

// Codec libraries print to stderr themselves (libpng's "libpng error: IDAT: ..." before OpenImageIO
// sees the error): their text is kept off the terminal while the file is decoded, and the message
// comes back through `error` instead. OpenImageIO's own unretrieved errors are not printed at exit.
bool decodes_completely(const std::string& path, std::string* error) {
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
  bool ok = decodes_completely_noisy(path, error);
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

bool decodes_completely_noisy(const std::string& path, std::string* error) {
  std::unique_ptr<OIIO::ImageInput> in;
  bool ok = decode_rows(path, error, in);
  if (in) {  // closed and its errors taken here, inside the quiet window, not at exit
    in->close();
    (void)in->geterror();
    in.reset();
  }
  return ok;
}

bool decode_rows(const std::string& path, std::string* error, std::unique_ptr<OIIO::ImageInput>& in) {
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
    if (!decodes_completely(path, error)) return false;
    OIIO::ImageSpec spec;
    if (!ts_->get_imagespec(OIIO::ustring(path), 0, spec)) {
      *error = one_line(ts_->geterror());
      return false;
    }
    out->width = spec.width;
    out->height = spec.height;
    out->channels = spec.nchannels;
    out->is_float = is_float_type(spec.format);
    out->colorspace = spec.get_string_attribute("oiio:ColorSpace");
    return true;
  }
  void* handle(const std::string& path) override { return ts_->get_texture_handle(OIIO::ustring(path)); }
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
