// Texture nodes against their closed forms, the image texture against OpenImageIO's own lookups,
// texture-valued parameters, and the normal perturbations.
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/texture.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "core/error.h"
#include "pbs/graph.h"
#include "sampling/hash.h"

using namespace nytr;
using namespace nytr::pbs;
using json = nlohmann::json;

namespace {

// A material whose lambert colour is the texture node `tex` (given as the JSON of extra nodes).
CompiledMaterial with_texture(const std::string& nodes, const std::string& color = "tex") {
  json tree = json::parse(R"({"nodes": {)" + nodes + R"(, "out": {"type": "lambert", "color": ")" + color +
                          R"("}}, "output": "out"})");
  return compile_material(tree, "m", "scene.json", "/materials/m", std::filesystem::temp_directory_path().string());
}

// The value the material's colour slot takes at `sp` (unclamped: read from the registers).
Color value_at(const CompiledMaterial& m, const ShadingPoint& sp) { return m.program.eval(m.terms[0].color, sp); }

ShadingPoint at_uv(float u, float v) {
  ShadingPoint sp;
  sp.uv = Vec2(u, v);
  return sp;
}

std::string error_of(const std::string& nodes, const std::string& color = "tex") {
  try {
    with_texture(nodes, color);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Texture, CheckerClosedForm) {
  auto m = with_texture(R"("tex": {"type": "checker", "color1": [1, 0, 0], "color2": [0, 0, 1], "scale": 4})");
  for (float u : {0.01f, 0.3f, 0.62f, 0.99f})
    for (float v : {0.05f, 0.26f, 0.74f}) {
      bool even = ((int(std::floor(u * 4)) + int(std::floor(v * 4))) % 2) == 0;
      EXPECT_EQ(value_at(m, at_uv(u, v)), even ? Color(1, 0, 0) : Color(0, 0, 1)) << u << "," << v;
    }
  auto m3 =
      with_texture(R"("tex": {"type": "checker", "color1": 1, "color2": 0, "scale": 0.5, "coordinates": "world"})");
  ShadingPoint sp;
  sp.P = Vec3(1.f, 3.f, -1.f);  // floor: 0 + 1 + -1 = 0: even
  EXPECT_EQ(value_at(m3, sp).r, 1.f);
  sp.P = Vec3(2.5f, 0.f, 0.f);  // 1: odd
  EXPECT_EQ(value_at(m3, sp).r, 0.f);
}

TEST(Texture, GridClosedForm) {
  auto m = with_texture(R"("tex": {"type": "grid", "line_color": 0, "fill_color": 1, "scale": 10, "line_width": 0.2})");
  EXPECT_EQ(value_at(m, at_uv(0.35f, 0.55f)).r, 1.f);   // cell centres
  EXPECT_EQ(value_at(m, at_uv(0.305f, 0.55f)).r, 0.f);  // 0.05 of a cell from a line: inside the 0.1 half-width
  EXPECT_EQ(value_at(m, at_uv(0.35f, 0.695f)).r, 0.f);  // just below a horizontal line
  EXPECT_EQ(value_at(m, at_uv(0.315f, 0.55f)).r, 1.f);  // 0.15 of a cell away: fill
}

TEST(Texture, MathOperations) {
  struct Case {
    std::string op;
    float a, b, expect;
  } cases[] = {{"add", 2, 3, 5},     {"subtract", 2, 3, -1}, {"multiply", 2, 3, 6},         {"divide", 3, 2, 1.5f},
               {"divide", 3, 0, 0},  {"power", 2, 3, 8},     {"power", -2, 0.5f, 0},        {"minimum", 2, 3, 2},
               {"maximum", 2, 3, 3}, {"abs", -4, 0, 4},      {"one_minus", 0.25f, 0, 0.75f}};
  for (const Case& c : cases) {
    auto m = with_texture(R"("tex": {"type": "math", "operation": ")" + c.op + R"(", "a": )" + std::to_string(c.a) +
                          R"(, "b": )" + std::to_string(c.b) + "}");
    EXPECT_FLOAT_EQ(value_at(m, {}).r, c.expect) << c.op;
  }
  auto clamp = with_texture(R"("tex": {"type": "math", "operation": "clamp", "a": [-1, 0.5, 7], "min": 0, "max": 2})");
  EXPECT_EQ(value_at(clamp, {}), Color(0.f, 0.5f, 2.f));
  auto remap = with_texture(
      R"("tex": {"type": "math", "operation": "remap", "a": [100, 150, 300], "min": 100, "max": 200, "to_min": 1, "to_max": 3})");
  EXPECT_EQ(value_at(remap, {}), Color(1.f, 2.f, 5.f));  // not clamped: 300 maps to 5
}

TEST(Texture, RampInterpolations) {
  const std::string stops = R"("stops": [[0, [0, 0, 0]], [0.5, [1, 0, 0]], [1, [1, 1, 1]]])";
  auto lin = with_texture(
      R"("tex": {"type": "ramp", "input": "u", "min": 10, "max": 20, )" + stops +
      R"(}, "u": {"type": "math", "operation": "multiply", "a": "uvn", "b": 100}, "uvn": {"type": "separate", "input": "uvc", "channel": "r"}, "uvc": {"type": "uv"})");
  // input = 100 u; t = (100 u - 10) / 10.
  EXPECT_NEAR(value_at(lin, at_uv(0.125f, 0)).r, 0.5f, 1e-5f);  // t = 0.25: halfway to red
  EXPECT_NEAR(value_at(lin, at_uv(0.175f, 0)).g, 0.5f, 1e-5f);  // t = 0.75: halfway red -> white
  EXPECT_EQ(value_at(lin, at_uv(0.05f, 0)), Color(0.f));        // below: the first stop
  EXPECT_EQ(value_at(lin, at_uv(0.5f, 0)), Color(1.f));         // above: the last
  auto hard = with_texture(R"("tex": {"type": "ramp", "input": 0.75, "interpolation": "constant", )" + stops + "}");
  EXPECT_EQ(value_at(hard, {}), Color(1, 0, 0));
  auto smooth = with_texture(R"("tex": {"type": "ramp", "input": 0.25, "interpolation": "smooth", )" + stops + "}");
  EXPECT_NEAR(value_at(smooth, {}).r, 0.5f, 1e-5f);  // smoothstep(0.5) = 0.5 at the midpoint
  auto smooth_q = with_texture(R"("tex": {"type": "ramp", "input": 0.125, "interpolation": "smooth", )" + stops + "}");
  EXPECT_NEAR(value_at(smooth_q, {}).r, 0.25f * 0.25f * (3.f - 0.5f), 1e-5f);  // smoothstep(0.25)
  auto hyps = with_texture(R"("tex": {"type": "ramp", "input": 5000, "min": 0, "max": 4000, "preset": "hypsometric"})");
  EXPECT_NEAR(value_at(hyps, {}).r, 0.95f, 1e-5f);  // above the top: snow
}

TEST(Texture, SeparateAndBlend) {
  auto r = with_texture(R"("tex": {"type": "separate", "input": [0.2, 0.4, 0.9], "channel": "b"})");
  EXPECT_FLOAT_EQ(value_at(r, {}).g, 0.9f);
  auto l = with_texture(R"("tex": {"type": "separate", "input": [1, 0, 0], "channel": "luminance"})");
  EXPECT_FLOAT_EQ(value_at(l, {}).r, 0.2126f);
  auto b = with_texture(R"("tex": {"type": "blend", "a": [1, 0, 0], "b": [0, 0, 1], "factor": 0.25})");
  EXPECT_EQ(value_at(b, {}), Color(0.75f, 0.f, 0.25f));
}

TEST(Texture, GeometricInputs) {
  ShadingPoint sp;
  sp.P = Vec3(1, 2, 3);
  sp.P_object = Vec3(-1, -2, 1234.5f);
  sp.uv = Vec2(0.25f, 0.75f);
  sp.object_id = 7;
  EXPECT_EQ(value_at(with_texture(R"("tex": {"type": "uv"})"), sp), Color(0.25f, 0.75f, 0.f));
  EXPECT_EQ(value_at(with_texture(R"("tex": {"type": "position"})"), sp), sp.P);
  EXPECT_EQ(value_at(with_texture(R"("tex": {"type": "position", "space": "object"})"), sp), sp.P_object);
  EXPECT_EQ(value_at(with_texture(R"("tex": {"type": "object_id"})"), sp).r, 7.f);
  auto rnd = with_texture(R"("tex": {"type": "object_id", "output": "random"})");
  Color c7 = value_at(rnd, sp);
  sp.object_id = 8;
  EXPECT_NE(value_at(rnd, sp), c7);
  sp.object_id = 7;
  EXPECT_EQ(value_at(rnd, sp), c7);  // a pure function of the id
  auto elev = with_texture(R"("tex": {"type": "elevation"})");
  EXPECT_TRUE(elev.needs_object_space());
  EXPECT_FLOAT_EQ(value_at(elev, sp).r, 1234.5f);
  EXPECT_FLOAT_EQ(value_at(with_texture(R"("tex": {"type": "elevation", "up": "y", "space": "world"})"), sp).r, 2.f);

  // Slope and aspect on terrain (z up, north +y): a normal tilted 30 degrees towards the east
  // faces east (aspect 90) with slope 30.
  auto slope = with_texture(R"("tex": {"type": "slope"})");
  auto aspect = with_texture(R"("tex": {"type": "aspect"})");
  auto tilt = [](float az_deg, float slope_deg) {
    float a = glm::radians(az_deg), s = glm::radians(slope_deg);
    return Vec3(std::sin(a) * std::sin(s), std::cos(a) * std::sin(s), std::cos(s));  // east, north, up
  };
  for (float az : {0.f, 45.f, 90.f, 180.f, 270.f, 300.f}) {
    sp.N_object = tilt(az, 30.f);
    EXPECT_NEAR(value_at(slope, sp).r, 30.f, 1e-3f) << az;
    EXPECT_NEAR(value_at(aspect, sp).r, az, 1e-3f) << az;
  }
  sp.N_object = Vec3(0, 0, 1);
  EXPECT_NEAR(value_at(slope, sp).r, 0.f, 1e-3f);
  EXPECT_EQ(value_at(aspect, sp).r, 0.f);  // flat: 0 by definition
  // y up: north is -z.
  sp.N = glm::normalize(Vec3(0, 1, -1));
  EXPECT_NEAR(value_at(with_texture(R"("tex": {"type": "aspect", "up": "y", "space": "world"})"), sp).r, 0.f, 1e-3f);
  EXPECT_NEAR(value_at(with_texture(R"("tex": {"type": "slope", "up": "y", "space": "world"})"), sp).r, 45.f, 1e-3f);

  sp.N = Vec3(0, 0, 1);
  sp.wo = glm::normalize(Vec3(1, 0, 1));
  EXPECT_NEAR(value_at(with_texture(R"("tex": {"type": "facing_ratio"})"), sp).r, std::sqrt(0.5f), 1e-6f);
}

TEST(Texture, ValueNoiseProperties) {
  // Range, smoothness, lattice behaviour: the fade has zero slope at lattice points.
  double sum = 0;
  sampling::Pcg32 rng(3);
  for (int i = 0; i < 20000; ++i) {
    Vec3 p(rng.next_float() * 50.f - 25.f, rng.next_float() * 50.f, rng.next_float() * 10.f);
    float n = value_noise(p, 0);
    ASSERT_GE(n, 0.f);
    ASSERT_LE(n, 1.f);
    sum += n;
    EXPECT_LT(std::abs(value_noise(p + Vec3(1e-3f, 0, 0), 0) - n), 0.01f);  // continuous (slope <= 1.875 per cell)
  }
  EXPECT_NEAR(sum / 20000, 0.5, 0.02);
  Vec3 lattice(3, -2, 5);
  float at = value_noise(lattice, 0);
  EXPECT_LT(std::abs(value_noise(lattice + Vec3(1e-2f, 0, 0), 0) - at), 1e-4f);  // flat: O(h^3)
  EXPECT_NE(value_noise(Vec3(0.5f), 0), value_noise(Vec3(0.5f), 1));             // the seed matters
}

TEST(Texture, FractalNoiseIsTheWeightedOctaveSum) {
  Vec3 p(0.3f, 1.7f, -2.2f);
  EXPECT_FLOAT_EQ(fractal_noise(p, 1.f, 2.f, 0.5f, 9), value_noise(p, 9));
  float two = (value_noise(p, 9) + 0.5f * value_noise(p * 2.f, 10)) / 1.5f;
  EXPECT_FLOAT_EQ(fractal_noise(p, 2.f, 2.f, 0.5f, 9), two);
  float half = (value_noise(p, 9) + 0.5f * 0.5f * value_noise(p * 2.f, 10)) / 1.25f;  // fractional octave
  EXPECT_FLOAT_EQ(fractal_noise(p, 1.5f, 2.f, 0.5f, 9), half);
  auto m = with_texture(
      R"("tex": {"type": "fractal_noise", "scale": 3, "octaves": 2, "gain": 0.5, "seed": 9, "coordinates": "world"})");
  ShadingPoint sp;
  sp.P = p / 3.f;
  EXPECT_NEAR(value_at(m, sp).r, two, 1e-6f);
}

TEST(Texture, EveryScalarAndColourParameterTakesATexture) {
  json tree = json::parse(R"({"nodes": {
      "c": {"type": "checker", "color1": 0.9, "color2": 0.1, "scale": 2},
      "r": {"type": "checker", "color1": 0.2, "color2": 0.8, "scale": 2},
      "d": {"type": "rough_conductor", "preset": "perfect", "roughness": "r", "color": "c"},
      "g": {"type": "phong", "diffuse": "c", "specular": 0.1, "exponent": "e"},
      "e": {"type": "math", "operation": "multiply", "a": "c", "b": 100},
      "em": {"type": "emission", "color": [1, 2, 3], "strength": "c"},
      "mx": {"type": "mix", "a": "d", "b": "g", "factor": "c"},
      "out": {"type": "add", "a": "mx", "b": "em"}}, "output": "out"})");
  auto m = compile_material(tree, "m", "scene.json", "/materials/m", ".");
  EXPECT_TRUE(m.has_textured_emission());
  ShadingPoint even = at_uv(0.25f, 0.25f), odd = at_uv(0.75f, 0.25f);
  EXPECT_NEAR(m.emission(even, true).b, 3.f * 0.9f, 1e-5f);
  EXPECT_NEAR(m.emission(odd, true).b, 3.f * 0.1f, 1e-5f);
  EXPECT_NEAR(m.average_emission().b, 3.f * 0.5f, 1e-5f);  // half the cells each
  BSDF be(Frame(), Vec3(0, 0, 1)), bo(Frame(), Vec3(0, 0, 1));
  m.build_bsdf(even, be);
  m.build_bsdf(odd, bo);
  ASSERT_EQ(be.lobe_count(), 2);
  // Mix factor 0.9 vs 0.1 and different roughness and exponent: the responses differ.
  Vec3 wo = glm::normalize(Vec3(0.3f, 0, 1)), wi = glm::normalize(Vec3(-0.3f, 0, 1));
  EXPECT_GT(std::abs(be.f(wo, wi).r - bo.f(wo, wi).r), 0.05f);
}

TEST(Texture, NormalMapTiltsTheFrame) {
  auto make = [](const std::string& color) {
    return compile_material(json::parse(R"({"nodes": {"d": {"type": "lambert"},
        "n": {"type": "normal_map", "input": "d", "color": )" +
                                        color + R"(}}, "output": "n"})"),
                            "m", "s.json", "/m", ".");
  };
  ShadingPoint sp;
  sp.N = Vec3(0, 0, 1);
  sp.wo = Vec3(0, 0, 1);
  sp.dpdu = Vec3(2, 0, 0);
  sp.dpdv = Vec3(0, 3, 0);
  CompiledMaterial::Registers regs;
  auto flat = make("[0.5, 0.5, 1]");
  flat.eval_textures(sp, regs);
  EXPECT_NEAR(glm::dot(flat.shading_normal(sp, regs, Vec3(0, 0, 1)), Vec3(0, 0, 1)), 1.f, 1e-6f);
  auto tilt = make("[0.75, 0.5, 1]");  // tangent-space (0.5, 0, 1): towards +dP/du by atan(0.5)
  tilt.eval_textures(sp, regs);
  Vec3 n = tilt.shading_normal(sp, regs, Vec3(0, 0, 1));
  EXPECT_NEAR(n.x, std::sin(std::atan(0.5f)), 1e-5f);
  EXPECT_NEAR(n.y, 0.f, 1e-6f);
  auto tilt_v = make("[0.5, 0.75, 1]");
  sp.dpdv = Vec3(0, -3, 0);  // mirrored uv layout: tangent y follows dP/dv
  tilt_v.eval_textures(sp, regs);
  EXPECT_LT(tilt_v.shading_normal(sp, regs, Vec3(0, 0, 1)).y, -0.4f);
  BSDF b(Frame(sp.N), Vec3(0, 0, 1));
  tilt.build_bsdf(sp, b);
  EXPECT_NEAR(b.frame().n.x, std::sin(std::atan(0.5f)), 1e-5f);
}

TEST(Texture, PerturbedNormalsLeakNoLightThroughTheHorizon) {
  // A normal map tilted 80 degrees seen at grazing angles: the mirror direction about the shading
  // normal must stay above the geometric surface, for every view direction.
  auto m = compile_material(json::parse(R"({"nodes": {"d": {"type": "mirror"},
        "n": {"type": "normal_map", "input": "d", "color": [0.99, 0.5, 0.59]}}, "output": "n"})"),
                            "m", "s.json", "/m", ".");
  ShadingPoint sp;
  sp.N = Vec3(0, 0, 1);
  sp.dpdu = Vec3(1, 0, 0);
  sp.dpdv = Vec3(0, 1, 0);
  CompiledMaterial::Registers regs;
  m.eval_textures(sp, regs);
  for (float phi = 0.f; phi < 6.28f; phi += 0.2f)
    for (float theta : {0.1f, 0.8f, 1.3f, 1.5f, 1.56f}) {
      sp.wo = Vec3(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
      Vec3 n = m.shading_normal(sp, regs, Vec3(0, 0, 1));
      EXPECT_GE(glm::dot(reflect(sp.wo, n), Vec3(0, 0, 1)), 0.f) << phi << " " << theta;
      EXPECT_NEAR(glm::length(n), 1.f, 1e-5f);
    }
}

TEST(Texture, BumpOfALinearRampTiltsByItsSlope) {
  // h(u) = u, strength k: the displaced tangent is dP/du + k N, so n = normalize(-k, 0, 1).
  auto m = compile_material(json::parse(R"({"nodes": {"d": {"type": "lambert"}, "uv": {"type": "uv"},
        "h": {"type": "separate", "input": "uv", "channel": "r"},
        "b": {"type": "bump", "input": "d", "height": "h", "strength": 0.5}}, "output": "b"})"),
                            "m", "s.json", "/m", ".");
  EXPECT_TRUE(m.needs_differentials());
  ShadingPoint sp;
  sp.N = Vec3(0, 0, 1);
  sp.wo = Vec3(0, 0, 1);
  sp.dpdu = Vec3(1, 0, 0);
  sp.dpdv = Vec3(0, 1, 0);
  sp.uv = Vec2(0.3f, 0.3f);
  CompiledMaterial::Registers regs;
  m.eval_textures(sp, regs);
  Vec3 n = m.shading_normal(sp, regs, Vec3(0, 0, 1));
  Vec3 expect = glm::normalize(Vec3(-0.5f, 0, 1));
  EXPECT_NEAR(n.x, expect.x, 1e-3f);
  EXPECT_NEAR(n.z, expect.z, 1e-3f);
}

TEST(Texture, GraphErrorsNameTheNodeAndTheChoices) {
  EXPECT_NE(
      error_of(R"("tex": {"type": "checker", "coordinates": "polar"})")
          .find("/materials/m/nodes/tex/coordinates: 'polar' is not a valid coordinates; valid: uv, world, object"),
      std::string::npos);
  EXPECT_NE(error_of(R"("tex": {"type": "ramp", "stops": [[0.5, 1], [0.2, 0]]})").find("/nodes/tex/stops"),
            std::string::npos);
  EXPECT_NE(error_of(R"("tex": {"type": "fractal_noise", "octaves": 40})").find("/nodes/tex/octaves: value 40"),
            std::string::npos);
  EXPECT_NE(error_of(R"("tex": {"type": "aspect", "up": "x"})").find("aspect needs up = z"), std::string::npos);
  EXPECT_NE(error_of(R"("tex": {"type": "image_texture", "file": "no-such-image.png"})").find("cannot read texture"),
            std::string::npos);
  // The texture-valued lambert colour fed from a light-integration node: illumination into reflectance.
  EXPECT_NE(error_of(R"("tex": {"type": "mirror"})").find("illumination fed back into reflectance"), std::string::npos);
  // normal_map over part of a mix: one frame per BSDF.
  std::string partial;
  try {
    compile_material(json::parse(R"({"nodes": {"a": {"type": "lambert"}, "b": {"type": "mirror"},
        "n": {"type": "normal_map", "input": "a"}, "mx": {"type": "mix", "a": "n", "b": "b"}}, "output": "mx"})"),
                     "m", "s.json", "/materials/m", ".");
  } catch (const InputError& e) {
    partial = e.what();
  }
  EXPECT_NE(partial.find("/materials/m/nodes/n: 'n' perturbs the shading normal of part of the material only"),
            std::string::npos)
      << partial;
}

TEST(Texture, TooManyNodesIsAnError) {
  std::string nodes = R"("t0": {"type": "uv"})";
  for (int i = 1; i <= TextureProgram::kMaxOps; ++i)
    nodes += ", \"t" + std::to_string(i) + R"(": {"type": "math", "operation": "add", "a": "t)" +
             std::to_string(i - 1) + "\"}";
  EXPECT_NE(error_of(nodes, "t" + std::to_string(TextureProgram::kMaxOps)).find("too many texture nodes"),
            std::string::npos);
}

// ---- image textures ---------------------------------------------------------------------------

namespace {

std::string write_image(const std::string& name, int w, int h, int channels, OIIO::TypeDesc type,
                        const std::function<float(int, int, int)>& value) {
  std::string path = (std::filesystem::temp_directory_path() / ("nytr_texture_test_" + name)).string();
  std::vector<float> px(size_t(w) * size_t(h) * size_t(channels));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < channels; ++c)
        px[(size_t(y) * size_t(w) + size_t(x)) * size_t(channels) + size_t(c)] = value(x, y, c);
  auto out = OIIO::ImageOutput::create(path);
  OIIO::ImageSpec spec(w, h, channels, type);
  EXPECT_TRUE(out && out->open(path, spec) && out->write_image(OIIO::TypeDesc::FLOAT, px.data()) && out->close());
  return path;
}

float srgb_decode(float v) { return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f); }

}  // namespace

TEST(ImageTexture, MatchesOpenImageIOsOwnLookups) {
  std::string path = write_image("ramp.exr", 32, 16, 3, OIIO::TypeDesc::FLOAT, [](int x, int y, int c) {
    return float(x) / 31.f + float(c) * 0.25f + float(y % 4) * 0.1f;
  });
  auto m = with_texture(R"("tex": {"type": "image_texture", "file": ")" + path + R"(", "scale": 2})");
  EXPECT_TRUE(m.needs_differentials());
  OIIO::TextureSystem* ts = OIIO::TextureSystem::create(false);
  ts->attribute("automip", 1);
  OIIO::TextureOpt opt;
  opt.swrap = opt.twrap = OIIO::TextureOpt::WrapPeriodic;
  sampling::Pcg32 rng(5);
  for (int i = 0; i < 200; ++i) {
    ShadingPoint sp = at_uv(rng.next_float() * 3.f - 1.f, rng.next_float());
    float w = i < 100 ? 0.f : rng.next_float() * 0.2f;  // point lookups, then wide footprints
    sp.duv_dx = Vec2(w, 0.3f * w);
    sp.duv_dy = Vec2(-0.2f * w, w);
    float ref[3];
    ASSERT_TRUE(ts->texture(OIIO::ustring(path), opt, sp.uv.x, 1.f - sp.uv.y, sp.duv_dx.x, -sp.duv_dx.y, sp.duv_dy.x,
                            -sp.duv_dy.y, 3, ref));
    Color got = value_at(m, sp);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], 2.f * ref[c], 1e-5f) << i;
  }
  OIIO::TextureSystem::destroy(ts);
}

TEST(ImageTexture, TexelCentresAreExactAndWrapModesHold) {
  // 4x2 image, row 0 at the top; texel (x, y) has value x + 10 y in the red channel. Bilinear
  // filtering reproduces texel values at texel centres (the default smart-bicubic smooths them).
  std::string path = write_image("grid.exr", 4, 2, 3, OIIO::TypeDesc::FLOAT,
                                 [](int x, int y, int c) { return c == 0 ? float(x + 10 * y) : 0.f; });
  auto clamp = with_texture(R"("tex": {"type": "image_texture", "file": ")" + path +
                            R"(", "wrap": "clamp", "interpolation": "linear"})");
  auto black = with_texture(R"("tex": {"type": "image_texture", "file": ")" + path +
                            R"(", "wrap": "black", "interpolation": "linear"})");
  auto periodic =
      with_texture(R"("tex": {"type": "image_texture", "file": ")" + path + R"(", "interpolation": "linear"})");
  auto closest =
      with_texture(R"("tex": {"type": "image_texture", "file": ")" + path + R"(", "interpolation": "closest"})");
  EXPECT_NEAR(value_at(closest, at_uv(0.30f, 0.45f)).r, 11.f, 1e-5f);  // nearest texel, no blending
  // uv (0,0) is the bottom-left: the bottom row is image row 1.
  EXPECT_NEAR(value_at(clamp, at_uv(0.125f, 0.25f)).r, 10.f, 1e-5f);
  EXPECT_NEAR(value_at(clamp, at_uv(0.875f, 0.75f)).r, 3.f, 1e-5f);
  EXPECT_NEAR(value_at(clamp, at_uv(1.6f, 0.75f)).r, 3.f, 1e-5f);       // clamped to the right edge
  EXPECT_NEAR(value_at(black, at_uv(1.6f, 0.75f)).r, 0.f, 1e-5f);       // black outside
  EXPECT_NEAR(value_at(periodic, at_uv(1.375f, 0.75f)).r, 1.f, 1e-5f);  // repeats
}

TEST(ImageTexture, ColourSpaceOfTheFileIsRespected) {
  // An 8-bit PNG is sRGB-encoded: the lookup is decoded to linear; colorspace linear keeps the values.
  std::string path = write_image("grey.png", 4, 4, 1, OIIO::TypeDesc::UINT8, [](int, int, int) { return 0.5f; });
  auto srgb = with_texture(R"("tex": {"type": "image_texture", "file": ")" + path + R"("})");
  auto lin = with_texture(R"("tex": {"type": "image_texture", "file": ")" + path + R"(", "colorspace": "linear"})");
  float stored = std::round(0.5f * 255.f) / 255.f;
  EXPECT_NEAR(value_at(srgb, at_uv(0.5f, 0.5f)).g, srgb_decode(stored), 1e-4f);  // one channel: grey
  EXPECT_NEAR(value_at(lin, at_uv(0.5f, 0.5f)).b, stored, 1e-4f);
  EXPECT_NE(error_of(R"("tex": {"type": "image_texture", "file": ")" + path + R"(", "colorspace": "acescg"})")
                .find("colorspace must be auto, srgb or linear"),
            std::string::npos);
}

TEST(ImageTexture, AverageIsTheImageMean) {
  std::string path =
      write_image("halves.exr", 16, 16, 3, OIIO::TypeDesc::FLOAT, [](int x, int, int) { return x < 8 ? 1.f : 3.f; });
  TextureFiles& files = TextureFiles::shared();
  uint32_t id = files.open(path, "auto", "s.json", "/x");
  EXPECT_NEAR(files.average(id).r, 2.f, 1e-4f);
  EXPECT_EQ(files.path(id), path);
}

TEST(TextureCompiler, SlotsRangesAndConstantsForAnyNode) {
  // The compiler other parts (the effector) use for their own nodes' parameters.
  Graph g = Graph::parse(json::parse(R"({"nodes": {"c": {"type": "checker", "scale": 2},
      "d": {"type": "phong", "diffuse": "c", "specular": 0.25, "exponent": 7}}, "output": "d"})"),
                         "m", "s.json", "/materials/m", ".");
  TextureProgram program;
  TextureCompiler tc(g, TextureFiles::shared(), program);
  const Node& d = g.nodes.at("d");
  TexSlot diffuse = tc.slot(d, "diffuse");
  EXPECT_FALSE(diffuse.is_constant());
  EXPECT_EQ(program.ops.size(), 1u);
  EXPECT_EQ(tc.slot(d, "diffuse").reg, diffuse.reg);  // one op per node, however often it is read
  EXPECT_EQ(program.eval(diffuse, at_uv(0.1f, 0.1f)), Color(0.8f));
  EXPECT_EQ(tc.constant(d, "exponent", 0, 10), 7.f);
  EXPECT_FLOAT_EQ(tc.ranged(d, "specular", 0, 1).value.r, 0.25f);
  try {
    tc.constant(d, "diffuse", 0, 1);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/materials/m/nodes/d/diffuse: this parameter must be a constant number"),
              std::string::npos);
  }
  try {
    tc.ranged(d, "exponent", 0, 5);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nodes/d/exponent: value 7"), std::string::npos);
  }
}

TEST(Texture, SeedsTakeTexturesToo) {
  auto m = with_texture(R"("s": {"type": "checker", "scale": 1, "color1": 3, "color2": 4},
      "tex": {"type": "value_noise", "seed": "s", "coordinates": "world"})");
  ShadingPoint sp;
  sp.P = Vec3(0.5f, 0.5f, 0.5f);
  EXPECT_FLOAT_EQ(value_at(m, sp).r, value_noise(Vec3(0.5f) * 4.f, 3));  // even cell: seed 3
}
