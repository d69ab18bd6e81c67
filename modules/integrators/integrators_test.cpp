// The integrator frame without a scene: pixel filters (normalisation, importance sampling against
// the filter, splat weights), splat records and their fixed-point sums (order independence), the
// wire form of TileStats and Splats, and configure()'s handling of settings.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "core/error.h"
#include "film/film.h"
#include "integrators/filter.h"
#include "integrators/integrator.h"
#include "integrators/splat.h"
#include "sampling/chi2.h"
#include "sampling/hash.h"
#include "scene/params.h"
#include "scene/scene.h"

using namespace nytr;
using namespace nytr::integrators;

namespace {

scene::FilterDesc filter(const std::string& type, float radius) {
  scene::FilterDesc d;
  d.type = type;
  d.radius = radius;
  return d;
}

}  // namespace

TEST(Filter, UnitBoxIsThePixelCornerPlusU) {
  PixelFilter f(filter("box", 0.5f));
  EXPECT_TRUE(f.is_unit_box());
  float w = 0;
  Vec2 p = f.sample_film(7, 3, Vec2(0.25f, 0.75f), &w);
  EXPECT_EQ(p, Vec2(7.25f, 3.75f));  // exactly: the images of before filters stay bit-identical
  EXPECT_EQ(w, 1.f);
  std::vector<PixelFilter::PixelWeight> pw;
  f.splat_weights(Vec2(7.9f, 3.1f), 16, 16, pw);
  ASSERT_EQ(pw.size(), 1u);
  EXPECT_EQ(pw[0].x, 7);
  EXPECT_EQ(pw[0].y, 3);
  EXPECT_EQ(pw[0].weight, 1.f);
  pw.clear();
  f.splat_weights(Vec2(-0.1f, 3.1f), 16, 16, pw);
  EXPECT_TRUE(pw.empty());
}

TEST(Filter, SamplesFollowTheFilterAndWeightsNormalise) {
  for (const auto& [type, radius_of_type] : std::vector<std::pair<std::string, float>>{
           {"box", 1.5f}, {"triangle", 1.f}, {"gaussian", 1.5f}, {"mitchell", 2.f}, {"blackman_harris", 2.f}}) {
    const float radius = radius_of_type;  // (clang 14 cannot capture a structured binding)
    PixelFilter f(filter(type, radius));
    EXPECT_FALSE(f.is_unit_box());
    // Offsets mapped to the unit square over [-r, r]²: their density is |f| / ∫|f| (tabulated).
    double abs_integral = 0;
    const int n = 400;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        Vec2 d(((i + 0.5f) / n * 2.f - 1.f) * radius, ((j + 0.5f) / n * 2.f - 1.f) * radius);
        abs_integral += std::abs(f.eval(d));
      }
    abs_integral *= sqr(2.0 * radius / n);
    sampling::Chi2Options o;
    o.samples = 200000;
    o.theta_bins = o.phi_bins = 10;
    double mean_weight = 0;
    auto r = sampling::chi2_square(
        [&](Vec2 u, float) -> std::optional<Vec2> {
          float w = 0;
          Vec2 d = f.sample(u, &w);
          mean_weight += w;
          EXPECT_LE(std::abs(d.x), radius);
          EXPECT_LE(std::abs(d.y), radius);
          return (d / radius + 1.f) * 0.5f;
        },
        [&](const Vec2& q) {
          Vec2 d = (q * 2.f - 1.f) * radius;
          return double(std::abs(f.eval(d))) / abs_integral * sqr(2.0 * radius);
        },
        o);
    EXPECT_TRUE(r.passed) << type << ": " << r.report;
    // E[w] = ∫f / ∫|f| · ∫|f| / ∫f = 1: the film's mean over samples is the filtered value.
    mean_weight /= double(o.samples);
    EXPECT_NEAR(mean_weight, 1.0, type == "mitchell" ? 0.02 : 1e-6) << type;
    // Splat weights over the pixels around any point sum to 1.
    std::vector<PixelFilter::PixelWeight> pw;
    f.splat_weights(Vec2(20.3f, 17.8f), 64, 64, pw);
    double sum = 0;
    for (const auto& p : pw) sum += p.weight;
    EXPECT_NEAR(sum, 1.0, 0.02) << type;
  }
}

TEST(Filter, MitchellHasNegativeLobes) {
  PixelFilter f(filter("mitchell", 2.f));
  EXPECT_LT(f.eval(Vec2(1.6f, 0.f)), 0.f);
  EXPECT_GT(f.eval(Vec2(0.f)), 0.f);
  int negative = 0;
  sampling::Pcg32 rng(3);
  for (int i = 0; i < 10000; ++i) {
    float w = 0;
    f.sample(Vec2(rng.next_float(), rng.next_float()), &w);
    negative += w < 0.f;
  }
  EXPECT_GT(negative, 0);
}

TEST(Splats, FixedPointSumsDoNotDependOnOrder) {
  // The same splats in two orders and two groupings give the same bits.
  std::vector<Splats::Record> all;
  sampling::Pcg32 rng(5);
  Splats a;
  for (int i = 0; i < 5000; ++i) {
    float v = std::exp(12.f * rng.next_float() - 6.f);  // values over 5 decades
    a.add(int(rng.next_float() * 8.f), int(rng.next_float() * 4.f), Color(v, 0.5f * v, 0.1f), Category(i % 3), i % 2,
          i % 5 == 0 ? 1 : -1);
  }
  std::vector<Splats::Record> rec = a.records();
  std::mt19937 shuffle(7);
  std::shuffle(rec.begin(), rec.end(), shuffle);
  Splats b1, b2;
  for (size_t i = 0; i < rec.size(); ++i) {
    const auto& r = rec[i];
    Splats& dst = i % 3 == 0 ? b1 : b2;
    if (r.flags & 1)
      dst.add(int(r.x), int(r.y), Color(r.L[0], r.L[1], r.L[2]), Category(r.category), r.group,
              (r.flags & 2) ? r.layer : -1);
  }
  SplatImage one(8, 4, 2, {"l0", "l1"}), two(8, 4, 2, {"l0", "l1"});
  one.add(a);
  two.add(b2);
  two.add(b1);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x) {
      EXPECT_EQ(one.beauty_sum(x, y), two.beauty_sum(x, y));
      EXPECT_EQ(one.layer_value(1, x, y, 3.0), two.layer_value(1, x, y, 3.0));
    }
  // The sum is the float sum to the fixed point's resolution.
  double direct = 0;
  for (const auto& r : a.records())
    if (r.x == 2 && r.y == 1) direct += r.L[0];
  EXPECT_NEAR(one.beauty_sum(2, 1).r, direct, 1e-6 * direct + 1e-4);
}

namespace {

// The same splats kept as records and summed in the task (Splats::set_image), the summed ones also
// through their wire form: every channel the owner's image holds is the same bits, the light
// breakdown's parts (add_fx) included.
void expect_summed_equals_records(float huge, bool overflows) {
  constexpr int W = 8, H = 4, G = 2, L = 3;
  Splats records, summed;
  summed.set_image(W, H, G, L, true);
  sampling::Pcg32 rng(11);
  for (int i = 0; i < 5000; ++i) {
    float v = std::exp(12.f * rng.next_float() - 6.f);
    if (i % 997 == 0) v = std::numeric_limits<float>::quiet_NaN();
    if (i % 13 == 0) v = huge;  // many on few pixels: sums past 2^63 units when huge is large
    const int x = i % 13 == 0 ? 3 : int(rng.next_float() * W), y = i % 13 == 0 ? 2 : int(rng.next_float() * H);
    const int group = i % 3 == 0 ? -1 : i % 2, layer = i % 5 == 0 ? i % 3 : -1;
    for (Splats* s : {&records, &summed}) {
      if (i % 7 == 0)
        s->add_layer_only(x, y, Color(0.25f * v, v, 0.1f), 1 + i % 2);
      else if (i % 11 == 0)
        s->add_fx(x, y, Color(v, 0.75f * v, 0.2f), FxChannel(i % 4));
      else
        s->add(x, y, Color(v, 0.5f * v, 0.1f), Category(i % 3), group, layer);
    }
  }
  EXPECT_FALSE(records.summed());
  ASSERT_TRUE(summed.summed());
  EXPECT_EQ(summed.size(), records.size());
  // Only the splats whose sums would leave 64 bits stay records.
  EXPECT_EQ(summed.records().empty(), !overflows);
  const std::vector<uint8_t> bytes = summed.serialize();
  const Splats back = Splats::deserialize(bytes.data(), bytes.size(), W, H, G, L, true);
  const std::vector<std::string> layers = {"l0", "l1", "l2"};
  SplatImage a(W, H, G, layers, true), b(W, H, G, layers, true), c(W, H, G, layers, true);
  a.add(records);
  b.add(summed);
  c.add(back);
  EXPECT_GT(a.dropped(), 0u);
  EXPECT_EQ(b.dropped(), a.dropped());
  EXPECT_EQ(c.dropped(), a.dropped());
  film::FilmLayout layout{W, H, {"g0", "g1"}, true};
  film::Film fa(layout), fb(layout), fc(layout);
  a.add_to(fa);
  b.add_to(fb);
  c.add_to(fc);
  // A sample per pixel, so that the channels' means are the sums (the film divides by its count).
  for (film::Film* f : {&fa, &fb, &fc})
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) f->add_sample(x, y, film::SampleRecord{});
  double fx_total = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      for (const char* ch : {"emission", "direct", "indirect", "light.g0", "light.g1", "fx.direct_diffuse",
                             "fx.direct_specular", "fx.indirect_diffuse", "fx.indirect_specular"}) {
        EXPECT_EQ(fb.channel(ch, x, y), fa.channel(ch, x, y)) << ch << " " << x << "," << y;
        EXPECT_EQ(fc.channel(ch, x, y), fa.channel(ch, x, y)) << ch << " " << x << "," << y;
      }
      EXPECT_EQ(b.beauty_sum(x, y), a.beauty_sum(x, y));
      EXPECT_EQ(c.beauty_sum(x, y), a.beauty_sum(x, y));
      for (const char* ch : {"fx.direct_diffuse", "fx.direct_specular", "fx.indirect_diffuse", "fx.indirect_specular"})
        fx_total += fa.channel(ch, x, y).g;
      for (int l = 0; l < L; ++l) {
        EXPECT_EQ(b.layer_value(l, x, y, 3.0), a.layer_value(l, x, y, 3.0));
        EXPECT_EQ(c.layer_value(l, x, y, 3.0), a.layer_value(l, x, y, 3.0));
      }
    }
  EXPECT_GT(a.beauty_sum(3, 2).r, 0.f);
  EXPECT_GT(fx_total, 0.0);  // the fx splats landed, in the fx channels
}

}  // namespace

TEST(RadianceEstimate, SamplesAddUpToTheirMeans) {
  RadianceEstimate e;
  e.groups.assign(2, Color(0.f));
  film::EffectSample fx;
  fx.direct_diffuse = Color(1.f, 2.f, 3.f);
  fx.unshadowed = Color(4.f);
  fx.diffuse_albedo = Color(0.5f);
  const std::vector<Color> groups = {Color(1.f), Color(3.f)};
  e.add_sample(Color(4.f), Color(1.f), Color(2.f), Color(1.f), fx, groups);
  fx.indirect_specular = Color(2.f);
  e.add_sample(Color(8.f), Color(0.f), Color(6.f), Color(2.f), fx, groups);
  e.divide(2);
  EXPECT_EQ(e.L, Color(6.f));
  EXPECT_EQ(e.emission, Color(0.5f));
  EXPECT_EQ(e.direct, Color(4.f));
  EXPECT_EQ(e.indirect, Color(1.5f));
  EXPECT_EQ(e.direct_diffuse, Color(1.f, 2.f, 3.f));
  EXPECT_EQ(e.indirect_specular, Color(1.f));
  EXPECT_EQ(e.unshadowed, Color(4.f));
  EXPECT_EQ(e.diffuse_albedo, Color(0.5f));
  EXPECT_EQ(e.groups[0], Color(1.f));
  EXPECT_EQ(e.groups[1], Color(3.f));
  e.divide(0);  // no samples: the sums stay
  EXPECT_EQ(e.L, Color(6.f));
}

TEST(Splats, SummedInTheTaskIsTheSameBitsAsRecords) { expect_summed_equals_records(2.f, false); }

TEST(Splats, SummedInTheTaskKeepsSumsBeyond64Bits) {
  // 385 splats of 6e10 on one pixel: 2.3e13 radiance units, past 2^63 fixed-point units.
  expect_summed_equals_records(6e10f, true);
}

TEST(Splats, SummedFromSetImageUnlessTheSumsWouldBeTooLarge) {
  Splats early, late, big;
  early.set_image(64, 64, 0, 0);
  for (Splats* s : {&early, &late, &big})
    for (int i = 0; i < 10000; ++i) s->add(i % 64, i / 64 % 64, Color(1.f), Category::direct, -1, -1);
  late.set_image(64, 64, 0, 0);  // the records so far are summed too
  big.set_image(1 << 14, 1 << 14, 0, 0);
  EXPECT_TRUE(early.summed());
  EXPECT_TRUE(late.summed());
  EXPECT_FALSE(big.summed());
  EXPECT_EQ(big.records().size(), 10000u);
  SplatImage a(64, 64, 0, {}), b(64, 64, 0, {});
  a.add(early);
  b.add(late);
  EXPECT_EQ(a.beauty_sum(0, 0), Color(3.f));  // i = 0, 4096, 8192
  EXPECT_EQ(b.beauty_sum(0, 0), Color(3.f));
  EXPECT_EQ(a.beauty_sum(63, 63), Color(2.f));
  // A task's sum image goes back to the pool zeroed: the next task's sums start from 0.
  early.clear();
  early.add(5, 5, Color(2.f), Category::direct, -1, -1);
  SplatImage c(64, 64, 0, {});
  c.add(early);
  EXPECT_EQ(c.beauty_sum(0, 0), Color(0.f));
  EXPECT_EQ(c.beauty_sum(5, 5), Color(2.f));
}

TEST(Wire, SummedSplatsRejectAnotherLayoutAndBadBytes) {
  Splats s;
  s.set_image(2, 2, 1, 0);
  for (int i = 0; i < 100; ++i) s.add(i % 2, 1, Color(1.f), Category::indirect, 0, -1);
  ASSERT_TRUE(s.summed());
  const auto bytes = s.serialize();
  EXPECT_NO_THROW(Splats::deserialize(bytes.data(), bytes.size(), 2, 2, 1, 0));
  EXPECT_THROW(Splats::deserialize(bytes.data(), bytes.size(), 3, 2, 1, 0), InputError);
  EXPECT_THROW(Splats::deserialize(bytes.data(), bytes.size(), 2, 2, 0, 0), InputError);
  EXPECT_THROW(Splats::deserialize(bytes.data(), bytes.size(), 2, 2, 1, 1), InputError);
  EXPECT_THROW(Splats::deserialize(bytes.data(), bytes.size() - 1, 2, 2, 1, 0), InputError);
  for (size_t i = 4; i + 8 < bytes.size(); i += 5) {
    auto bad = bytes;
    bad[i] ^= 0x10;
    EXPECT_THROW(Splats::deserialize(bad.data(), bad.size(), 2, 2, 1, 0), InputError) << "byte " << i;
  }
  SplatImage other(2, 2, 0, {});
  EXPECT_THROW(other.add(s), RuntimeError);
  // The light breakdown's parts are part of the layout: sums made with them are refused without,
  // and the other way round.
  SplatImage with_fx(2, 2, 1, {}, true);
  EXPECT_THROW(with_fx.add(s), RuntimeError);
  EXPECT_THROW(Splats::deserialize(bytes.data(), bytes.size(), 2, 2, 1, 0, true), InputError);
  Splats f;
  f.set_image(2, 2, 1, 0, true);
  f.add_fx(1, 0, Color(1.f), FxChannel::indirect_specular);
  const auto fbytes = f.serialize();
  EXPECT_NO_THROW(Splats::deserialize(fbytes.data(), fbytes.size(), 2, 2, 1, 0, true));
  EXPECT_THROW(Splats::deserialize(fbytes.data(), fbytes.size(), 2, 2, 1, 0, false), InputError);
  // An fx splat on an image without fx is dropped and counted, in either form.
  Splats plain, plain_records;
  plain.set_image(2, 2, 1, 0);
  for (Splats* p : {&plain, &plain_records}) p->add_fx(0, 0, Color(1.f), FxChannel::direct_diffuse);
  SplatImage none(2, 2, 1, {});
  none.add(plain);
  none.add(plain_records);
  EXPECT_EQ(none.dropped(), 2u);
}

TEST(Splats, RoundToTheFixedPointHalfAwayFromZero) {
  // Values at and next to the halves of a 2^-24 unit, and over many magnitudes, both signs: the
  // sum of one splat is llround(value * 2^24) units, in either form.
  std::vector<float> values;
  for (int k = -6; k <= 6; ++k) {
    const float half = (float(k) + 0.5f) * 0x1p-24f;
    values.insert(values.end(), {half, std::nextafter(half, 1.f), std::nextafter(half, -1.f)});
  }
  sampling::Pcg32 rng(9);
  for (int i = 0; i < 200; ++i) values.push_back((rng.next_float() - 0.5f) * std::exp(30.f * rng.next_float() - 20.f));
  for (float v : values)
    for (bool sum : {false, true}) {
      Splats s;
      if (sum) s.set_image(1, 1, 0, 0);
      s.add(0, 0, Color(v), Category::direct, -1, -1);
      SplatImage img(1, 1, 0, {});
      img.add(s);
      const float expect = float(double(std::llround(double(v) * 16777216.0)) / 16777216.0);
      EXPECT_EQ(img.beauty_sum(0, 0).r, expect) << v << (sum ? " summed" : " records");
    }
}

TEST(Splats, AddToFilmDividesBySampleCount) {
  film::FilmLayout layout{4, 2, {"g"}, false};
  film::Film film(layout);
  film::SampleRecord s;
  s.L = Color(1.f);
  s.direct = Color(1.f);
  Color g(1.f);
  s.light_groups = &g;
  for (int k = 0; k < 4; ++k) film.add_sample(1, 1, s);  // 4 samples of 1
  Splats sp;
  sp.add(1, 1, Color(2.f), Category::indirect, 0, -1);
  sp.add(1, 1, Color(2.f), Category::indirect, 0, -1);
  SplatImage img(4, 2, 1, {});
  img.add(sp);
  img.add_to(film);
  EXPECT_NEAR(film.beauty(1, 1).r, 1.f + 4.f / 4.f, 1e-6f);
  EXPECT_NEAR(film.channel("indirect", 1, 1).r, 1.f, 1e-6f);
  EXPECT_NEAR(film.channel("direct", 1, 1).r, 1.f, 1e-6f);
  EXPECT_NEAR(film.channel("light.g", 1, 1).r, 2.f, 1e-6f);
  EXPECT_EQ(film.sample_count(1, 1), 4u);
}

TEST(Splats, NonFiniteAndHugeValuesAreDroppedAndCounted) {
  Splats sp;
  sp.add(0, 0, Color(std::numeric_limits<float>::quiet_NaN(), 0.f, 0.f), Category::direct, -1, -1);
  sp.add(0, 0, Color(1e30f), Category::direct, -1, -1);
  sp.add(0, 0, Color(3.f), Category::direct, -1, -1);
  SplatImage img(1, 1, 0, {});
  img.add(sp);
  EXPECT_EQ(img.dropped(), 2u);
  EXPECT_EQ(img.beauty_sum(0, 0), Color(3.f));
}

TEST(Wire, SplatsRoundTripAndRejectBadBytes) {
  Splats sp;
  sp.add(3, 1, Color(1.f, 2.f, 3.f), Category::emission, 1, -1);
  sp.add_layer_only(0, 0, Color(0.5f), 2);
  auto bytes = sp.serialize();
  Splats back = Splats::deserialize(bytes.data(), bytes.size(), 4, 2, 2, 3);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back.records()[0].x, 3u);
  EXPECT_EQ(back.records()[0].L[2], 3.f);
  EXPECT_EQ(back.records()[1].layer, 2);
  // Outside the image, an unknown group, a flipped byte, a truncation: InputErrors.
  EXPECT_THROW(Splats::deserialize(bytes.data(), bytes.size(), 3, 2, 2, 3), InputError);
  EXPECT_THROW(Splats::deserialize(bytes.data(), bytes.size(), 4, 2, 1, 3), InputError);
  auto bad = bytes;
  bad[20] ^= 1;
  EXPECT_THROW(Splats::deserialize(bad.data(), bad.size(), 4, 2, 2, 3), InputError);
  EXPECT_THROW(Splats::deserialize(bytes.data(), bytes.size() - 3, 4, 2, 2, 3), InputError);
  try {
    Splats::deserialize(bad.data(), bad.size(), 4, 2, 2, 3);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("splat data"), std::string::npos) << e.what();
  }
}

TEST(Wire, TileStatsRoundTrip) {
  TileStats s{12, 34, 5, 6};
  auto bytes = s.serialize();
  EXPECT_EQ(bytes.size(), 4u + 4u + 4u * 8u + 8u);
  EXPECT_EQ(TileStats::deserialize(bytes.data(), bytes.size()), s);
  bytes[9] ^= 0x40;
  EXPECT_THROW(TileStats::deserialize(bytes.data(), bytes.size()), InputError);
  TileStats sum = s;
  sum += s;
  EXPECT_EQ(sum.rays, 68u);
  EXPECT_EQ(sum.nonfinite, 12u);
}

namespace {

scene::SceneDesc scene_with(const std::string& integrator_json) {
  nlohmann::json doc = nlohmann::json::parse(
      R"({"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]}, "objects": [{"geometry": "none.nyg"}]})");
  if (!integrator_json.empty()) doc["integrator"] = nlohmann::json::parse(integrator_json);
  return scene::parse_scene(doc, "s.json", ".");
}

std::string input_error_path(const std::string& integrator_json) {
  try {
    configure(scene_with(integrator_json));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Configure, EveryRegisteredIntegratorFromDefaults) {
  for (const IntegratorInfo& i : integrator_registry()) {
    auto integ = configure(scene_with(R"({"type": ")" + i.name + R"("})"));
    ASSERT_TRUE(integ);
    EXPECT_EQ(integ->name(), i.name);
    std::string d = describe_integrator_text(i.name);
    EXPECT_NE(d.find(i.doc), std::string::npos);
    for (const SettingDoc& s : i.settings) EXPECT_NE(d.find(s.key), std::string::npos) << i.name << " " << s.key;
    for (const SettingDoc& s : common_settings()) EXPECT_NE(d.find(s.key), std::string::npos);
  }
  EXPECT_TRUE(configure(scene_with("")));
  EXPECT_THROW(describe_integrator_text("nope"), UsageError);
  EXPECT_NE(list_integrators_text().find("bdpt"), std::string::npos);
}

TEST(Configure, WrongValuesNameTheirJsonPath) {
  EXPECT_NE(input_error_path(R"({"type": "nope"})").find("/integrator/type"), std::string::npos);
  EXPECT_NE(input_error_path(R"({"direct": "both"})").find("/integrator/direct"), std::string::npos);
  EXPECT_NE(input_error_path(R"({"light_samples": 0})").find("/integrator/light_samples"), std::string::npos);
  EXPECT_NE(input_error_path(R"({"indirect": "photons"})").find("/integrator/indirect"), std::string::npos);
  EXPECT_NE(input_error_path(R"({"type": "bdpt", "strategies": 3})").find("/integrator/strategies"), std::string::npos);
  EXPECT_NE(input_error_path(R"({"filter": "lanczos"})").find("/integrator/filter"), std::string::npos);
  EXPECT_NE(input_error_path(R"({"filter": {"type": "gaussian", "radius": -1}})").find("/integrator/filter/radius"),
            std::string::npos);
  EXPECT_EQ(input_error_path(R"({"type": "pt", "direct": "light", "light_samples": 4, "filter": "mitchell"})"), "");
}

TEST(Configure, FilterDefaultsPerType) {
  EXPECT_EQ(scene_with("").integrator.filter.type, "box");
  EXPECT_EQ(scene_with("").integrator.filter.radius, 0.5f);
  EXPECT_EQ(scene_with(R"({"filter": "gaussian"})").integrator.filter.radius, 1.5f);
  EXPECT_EQ(scene_with(R"({"filter": {"type": "triangle"}})").integrator.filter.radius, 1.f);
  EXPECT_EQ(scene_with(R"({"filter": {"type": "mitchell", "radius": 3}})").integrator.filter.radius, 3.f);
}
