#include "pbs/material.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "pbs/graph.h"

namespace nytr::pbs {

Color Image::lookup(Vec2 uv) const {
  // Repeat wrap, bilinear between texel centres; v = 0 is the bottom row.
  float x = uv.x * float(width) - 0.5f;
  float y = (1.f - uv.y) * float(height) - 0.5f;
  float fx = std::floor(x), fy = std::floor(y);
  float tx = x - fx, ty = y - fy;
  auto wrap = [](long i, int n) { long m = i % n; return int(m < 0 ? m + n : m); };
  int x0 = wrap(long(fx), width), x1 = wrap(long(fx) + 1, width);
  int y0 = wrap(long(fy), height), y1 = wrap(long(fy) + 1, height);
  auto at = [&](int xi, int yi) {
    const float* p = &rgb[(size_t(yi) * size_t(width) + size_t(xi)) * 3];
    return Color(p[0], p[1], p[2]);
  };
  return (at(x0, y0) * (1 - tx) + at(x1, y0) * tx) * (1 - ty) + (at(x0, y1) * (1 - tx) + at(x1, y1) * tx) * ty;
}

Color Image::average() const {
  double s[3] = {0, 0, 0};
  for (size_t i = 0; i < rgb.size(); i += 3)
    for (int c = 0; c < 3; ++c) s[c] += rgb[i + size_t(c)];
  double n = std::max<double>(1, double(rgb.size() / 3));
  return Color(float(s[0] / n), float(s[1] / n), float(s[2] / n));
}

Color Texture::eval(const ShadingPoint& sp) const { return image->lookup(sp.uv) * scale; }

namespace {
float srgb_to_linear(float v) { return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f); }
}  // namespace

std::shared_ptr<const Image> ImageCache::load(const std::string& path, const std::string& colorspace,
                                              const std::string& file, const std::string& where) {
  std::string key = path + "|" + colorspace;
  if (auto it = images_.find(key); it != images_.end()) return it->second;
  if (colorspace != "auto" && colorspace != "srgb" && colorspace != "linear")
    throw InputError(file, where, "colorspace must be auto, srgb or linear (got '" + colorspace + "')");
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw InputError(file, where, "cannot read texture '" + path + "': " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || int64_t(spec.width) * spec.height > (int64_t(1) << 28))
    throw InputError(file, where, "texture '" + path + "' has an unusable size");
  auto img = std::make_shared<Image>();
  img->width = spec.width;
  img->height = spec.height;
  img->path = path;
  int nc = spec.nchannels;
  std::vector<float> raw(size_t(spec.width) * size_t(spec.height) * size_t(nc));
  if (!in->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, raw.data()))
    throw InputError(file, where, "cannot decode texture '" + path + "': " + in->geterror());
  bool srgb = colorspace == "srgb";
  if (colorspace == "auto") {
    std::string cs = spec.get_string_attribute("oiio:ColorSpace");
    bool is_float = spec.format.basetype == OIIO::TypeDesc::FLOAT || spec.format.basetype == OIIO::TypeDesc::HALF ||
                    spec.format.basetype == OIIO::TypeDesc::DOUBLE;
    srgb = cs.empty() ? !is_float : (cs == "sRGB" || cs == "srgb");
  }
  img->rgb.resize(size_t(spec.width) * size_t(spec.height) * 3);
  for (size_t i = 0, n = size_t(spec.width) * size_t(spec.height); i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      float v = raw[i * size_t(nc) + size_t(std::min(c, nc - 1 < 2 ? 0 : c))];
      if (!std::isfinite(v)) v = 0.f;
      img->rgb[i * 3 + size_t(c)] = srgb ? srgb_to_linear(v) : v;
    }
  }
  images_[key] = img;
  return img;
}

bool CompiledMaterial::has_emission() const {
  for (const ClosureTerm& t : terms)
    if (t.kind == ClosureTerm::Kind::emission) return true;
  return false;
}

bool CompiledMaterial::has_bsdf() const {
  for (const ClosureTerm& t : terms)
    if (t.kind != ClosureTerm::Kind::emission) return true;
  return false;
}

bool CompiledMaterial::emission_two_sided() const {
  for (const ClosureTerm& t : terms)
    if (t.kind == ClosureTerm::Kind::emission && t.two_sided) return true;
  return false;
}

Color CompiledMaterial::term_weight(const ClosureTerm& t, const ShadingPoint& sp) const {
  Color w = t.weight;
  for (const WeightFactor& f : t.factors) {
    float k = std::clamp(eval(f.slot, sp).r, 0.f, 1.f);
    w *= f.one_minus ? 1.f - k : k;
  }
  return w;
}

void CompiledMaterial::build_bsdf(const ShadingPoint& sp, BSDF& bsdf) const {
  for (const ClosureTerm& t : terms) {
    if (t.kind == ClosureTerm::Kind::emission) continue;
    Color w = term_weight(t, sp);
    Lobe lobe;
    Color c = glm::clamp(eval(t.color, sp), Color(0.f), Color(1.f));
    switch (t.kind) {
      case ClosureTerm::Kind::lambert:
        lobe.type = LobeType::lambert;
        lobe.lambert = {c};
        break;
      case ClosureTerm::Kind::phong: {
        Color ks = glm::clamp(eval(t.specular, sp), Color(0.f), Color(1.f));
        Color sum = c + ks;
        for (int i = 0; i < 3; ++i)
          if (sum[i] > 1.f) {
            c[i] /= sum[i];
            ks[i] /= sum[i];
          }
        lobe.type = LobeType::phong;
        lobe.phong = {c, ks, t.exponent};
        break;
      }
      case ClosureTerm::Kind::mirror:
        lobe.type = LobeType::mirror;
        lobe.mirror = {c};
        break;
      case ClosureTerm::Kind::dielectric:
        lobe.type = LobeType::dielectric;
        lobe.dielectric = {t.ior, c};
        break;
      case ClosureTerm::Kind::conductor:
        lobe.type = LobeType::conductor;
        lobe.conductor = {glm::max(eval(t.eta, sp), Color(0.f)), glm::max(eval(t.k, sp), Color(0.f))};
        w *= glm::max(eval(t.specular, sp), Color(0.f));
        break;
      case ClosureTerm::Kind::rough_conductor:
        lobe.type = LobeType::rough_conductor;
        lobe.rough_conductor = {glm::max(eval(t.eta, sp), Color(0.f)), glm::max(eval(t.k, sp), Color(0.f)), t.alpha};
        w *= glm::max(eval(t.specular, sp), Color(0.f));
        break;
      case ClosureTerm::Kind::rough_dielectric:
        lobe.type = LobeType::rough_dielectric;
        lobe.rough_dielectric = {t.ior, t.alpha, c};
        break;
      case ClosureTerm::Kind::lafortune:
        lobe.type = LobeType::lafortune;
        lobe.lafortune = {&lafortune_terms[t.lafortune], c, glm::max(eval(t.specular, sp), Color(0.f))};
        break;
      default: break;
    }
    bsdf.add(lobe, w);
  }
}

ViewResponse CompiledMaterial::view_response(const ShadingPoint& sp) const {
  BSDF b(Frame(sp.N), sp.N);
  build_bsdf(sp, b);
  return b.view_response();
}

Color CompiledMaterial::emission(const ShadingPoint& sp, bool front) const {
  Color L(0.f);
  for (const ClosureTerm& t : terms)
    if (t.kind == ClosureTerm::Kind::emission && (front || t.two_sided))
      L += term_weight(t, sp) * eval(t.color, sp) * t.strength;
  return L;
}

Color CompiledMaterial::average_emission() const {
  Color L(0.f);
  for (const ClosureTerm& t : terms) {
    if (t.kind != ClosureTerm::Kind::emission) continue;
    Color c = t.color.is_constant() ? t.color.value : textures[size_t(t.color.texture)].image->average() *
                                                          textures[size_t(t.color.texture)].scale;
    Color w = t.weight;
    for (const WeightFactor& f : t.factors) {
      float k = f.slot.is_constant() ? f.slot.value.r : 0.5f;
      w *= f.one_minus ? 1.f - k : k;
    }
    L += w * c * t.strength;
  }
  return L;
}

}  // namespace nytr::pbs
