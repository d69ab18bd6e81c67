#include "integrators/sppm/sppm.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

#include "core/check.h"
#include "core/error.h"
#include "core/parallel.h"
#include "film/film.h"
#include "integrators/direct.h"
#include "integrators/photon/photon_path.h"
#include "integrators/prepared_state.h"
#include "pbs/material.h"
#include "sampling/sampler.h"
#include "scene/params.h"
#include "scene/scene.h"
#include "world/world.h"

namespace nytr::integrators::sppm {

namespace {

constexpr int kTile = 16;                  // pixels per side of a visible-point task
constexpr uint32_t kPathsPerBatch = 4096;  // photon paths per photon task
constexpr int kPhotonRow = -16;            // photon paths of pass p use sampler row -16 - p
// Task costs in camera paths (PreparationPass::task_cost): a photon path, with the visible points
// its hits gather into, took about 1.5 times a camera path with its light sample (the Cornell box
// with a glass sphere, 128 x 128, 50000 paths a pass).
constexpr float kPhotonPathCost = 1.5f;

// One pixel's result of a visible-point task (copied as bytes: every member is trivially copyable).
struct VisibleOut {
  uint32_t pixel;
  float alpha;
  Color emission, direct;
  VisiblePoint vp;
  bool hit;
  float depth;
  Vec3 P, N;
  Color albedo;
  uint32_t object_id, material_id;
  uint64_t rays;
};
static_assert(std::is_trivially_copyable_v<VisibleOut>);

// One pixel's photons in a photon task: the flux they bring and how many they are.
struct PhotonSum {
  uint32_t pixel, M;
  Color phi;
};
static_assert(std::is_trivially_copyable_v<PhotonSum>);

template <class T>
std::vector<uint8_t> to_bytes(const std::vector<T>& v, uint64_t head) {
  std::vector<uint8_t> out(8 + v.size() * sizeof(T));
  std::memcpy(out.data(), &head, 8);
  if (!v.empty()) std::memcpy(out.data() + 8, v.data(), v.size() * sizeof(T));
  return out;
}
template <class T>
std::vector<T> from_bytes(const std::vector<uint8_t>& b, uint64_t* head) {
  NYTR_CHECK(b.size() >= 8 && (b.size() - 8) % sizeof(T) == 0);
  std::memcpy(head, b.data(), 8);
  std::vector<T> v((b.size() - 8) / sizeof(T));
  if (!v.empty()) std::memcpy(v.data(), b.data() + 8, v.size() * sizeof(T));
  return v;
}

}  // namespace

// The visible points of a pass in a uniform grid of cells as wide as the largest radius, each
// point listed in every cell its sphere overlaps (at most 8), the cells hashed into a table
// (pbrt-v3's SPPM grid); built in pixel order, so the lists are the same for any thread count.
struct SppmIntegrator::Grid {
  Vec3 lo{0.f}, hi{0.f};
  float inv_cell = 1.f;
  uint32_t mask = 0;
  std::vector<uint32_t> start, items;
  uint32_t slot(int x, int y, int z) const {
    const uint64_t h =
        (uint64_t(uint32_t(x)) * 73856093u) ^ (uint64_t(uint32_t(y)) * 19349663u) ^ (uint64_t(uint32_t(z)) * 83492791u);
    return uint32_t(h) & mask;
  }
  int cell(float v, float o) const { return int(std::floor((v - o) * inv_cell)); }
};

SppmSettings parse_sppm_settings(const scene::Params& p) {
  SppmSettings s;
  s.passes = p.get_int("passes", s.passes, 1, 1 << 24);
  s.photons_per_pass = p.get_int("photons_per_pass", s.photons_per_pass, 1, 1 << 30);
  s.initial_radius = p.get_float("initial_radius", s.initial_radius, 0.f);
  s.alpha = p.get_float("alpha", s.alpha);
  if (!(s.alpha > 0.f && s.alpha < 1.f)) p.fail("alpha", "expected a number between 0 and 1 (exclusive)");
  s.max_depth = scene::parse_integrator(p).max_depth;
  return s;
}

std::vector<SettingDoc> sppm_settings() {
  return {{"passes", "int", "64", "camera + photon passes (the image is the same bits for any thread count)"},
          {"photons_per_pass", "int", "100000", "photon paths emitted per pass"},
          {"initial_radius", "number", "0",
           "gather radius before the first pass (scene units); 0: 5 pixels at the scene's bounding radius"},
          {"alpha", "number", "0.7", "fraction of a pass's photons a pixel keeps (0 < alpha < 1): the radius shrinks"}};
}

std::unique_ptr<Integrator> make_sppm(const scene::Params& p) {
  return std::make_unique<SppmIntegrator>(parse_sppm_settings(p), scene::parse_integrator(p).filter);
}

SppmIntegrator::SppmIntegrator(SppmSettings s, const scene::FilterDesc& filter) : settings_(s), filter_(filter) {}

void SppmIntegrator::attach(const world::World& w) {
  width_ = w.desc.film.width;
  height_ = w.desc.film.height;
  tiles_x_ = (width_ + kTile - 1) / kTile;
  tiles_y_ = (height_ + kTile - 1) / kTile;
  const float r0 = settings_.initial_radius > 0.f
                       ? settings_.initial_radius
                       : 5.f * w.lights.scene_radius() / float(std::max(1, std::max(width_, height_)));
  const size_t n = size_t(width_) * size_t(height_);
  pixels_.assign(n, PixelState{});
  for (PixelState& px : pixels_) px.R = r0;
  points_.assign(n, VisiblePoint{});
  first_.assign(n, FirstHit{});
  alpha_sum_.assign(n, 0.f);
  grid_.reset();
  rays_ = 0;
  passes_done_ = 0;
  photons_next_ = false;
}

std::optional<PreparationPass> SppmIntegrator::next_pass() const {
  if (passes_done_ >= settings_.passes) return std::nullopt;
  const std::string label = "sppm pass " + std::to_string(passes_done_ + 1) + "/" + std::to_string(settings_.passes);
  if (!photons_next_)
    return PreparationPass{label + ": visible points", uint32_t(tiles_x_ * tiles_y_), float(kTile * kTile)};
  const uint32_t batches = uint32_t((uint64_t(settings_.photons_per_pass) + kPathsPerBatch - 1) / kPathsPerBatch);
  return PreparationPass{label + ": photons", batches, kPhotonPathCost * float(kPathsPerBatch)};
}

std::vector<uint8_t> SppmIntegrator::run_pass_task(const world::World& w, uint32_t task) const {
  NYTR_CHECK(passes_done_ < settings_.passes);
  return photons_next_ ? photon_task(w, uint32_t(passes_done_), task) : visible_task(w, uint32_t(passes_done_), task);
}

void SppmIntegrator::finish_pass(const world::World& w, std::vector<std::vector<uint8_t>> results, int threads) {
  if (photons_next_) {
    photon_finish(std::move(results));
    if (passes_done_ < settings_.passes) trace_visible(w, threads);
  } else {
    visible_finish(std::move(results));
    photons_next_ = true;
  }
}

namespace {

constexpr char kStateMagic[4] = {'N', 'Y', 'S', 'P'};
constexpr uint32_t kStateVersion = 2;
enum class Stage : uint32_t { visible = 0, photons = 1, tiles = 2 };

}  // namespace

std::vector<uint8_t> SppmIntegrator::prepared_state() const {
  state::Writer out(kStateMagic, kStateVersion);
  const Stage stage = passes_done_ >= settings_.passes ? Stage::tiles : photons_next_ ? Stage::photons : Stage::visible;
  out.put(uint32_t(stage));
  out.put(uint32_t(passes_done_));
  out.put(uint32_t(width_));
  out.put(uint32_t(height_));
  if (stage == Stage::photons) {
    // The radii only: the visible points are a pure function of (world, pass), which the restoring
    // process traces again (one camera path per pixel) rather than receive (568 bytes a pixel).
    std::vector<float> R(pixels_.size());
    for (size_t i = 0; i < pixels_.size(); ++i) R[i] = pixels_[i].R;
    out.put_vector(R);
  } else if (stage == Stage::tiles) {
    out.put_vector(pixels_);
    out.put_vector(first_);
    out.put_vector(alpha_sum_);
    out.put(rays_);
  }
  return out.finish();
}

void SppmIntegrator::restore_prepared_state(const world::World& w, const uint8_t* data, size_t size) {
  state::Reader in(data, size, "sppm prepared state", kStateMagic, kStateVersion);
  const uint32_t stage = in.get<uint32_t>("stage");
  const uint32_t done = in.get<uint32_t>("passes done");
  const uint32_t width = in.get<uint32_t>("width"), height = in.get<uint32_t>("height");
  if (stage > uint32_t(Stage::tiles)) in.fail("unknown stage " + std::to_string(stage));
  if (width != uint32_t(width_) || height != uint32_t(height_))
    in.fail("made for a " + std::to_string(width) + " x " + std::to_string(height) + " film, not " +
            std::to_string(width_) + " x " + std::to_string(height_));
  if ((stage == uint32_t(Stage::tiles)) != (done == uint32_t(settings_.passes)) || done > uint32_t(settings_.passes) ||
      (stage == uint32_t(Stage::visible) && done != 0))
    in.fail(std::to_string(done) + " passes done at stage " + std::to_string(stage) + " of " +
            std::to_string(settings_.passes) + " passes");
  const size_t n = pixels_.size();
  passes_done_ = int(done);
  photons_next_ = stage == uint32_t(Stage::photons);
  if (stage == uint32_t(Stage::photons)) {
    const std::vector<float> R = in.get_vector<float>("radii", n);
    if (R.size() != n) in.fail("radii for " + std::to_string(R.size()) + " pixels, not " + std::to_string(n));
    for (size_t i = 0; i < n; ++i) {
      if (!(R[i] >= 0.f) || !std::isfinite(R[i]))
        in.fail("radius " + std::to_string(R[i]) + " of pixel " + std::to_string(i));
      pixels_[i].R = R[i];
    }
    in.expect_end();
    // This pass's visible points, traced again as the renderer traced them (one thread: a task
    // runs this, on a process whose other threads have tasks of their own).
    for (VisiblePoint& vp : points_) vp.valid = false;
    for (uint32_t t = 0; t < uint32_t(tiles_x_ * tiles_y_); ++t) {
      uint64_t head = 0;
      for (const VisibleOut& o : from_bytes<VisibleOut>(visible_task(w, done, t), &head)) points_[o.pixel] = o.vp;
    }
    build_grid();
    return;
  } else if (stage == uint32_t(Stage::tiles)) {
    std::vector<PixelState> px = in.get_vector<PixelState>("pixels", n);
    std::vector<FirstHit> first = in.get_vector<FirstHit>("first hits", n);
    std::vector<float> alpha = in.get_vector<float>("alpha", n);
    if (px.size() != n || first.size() != n || alpha.size() != n) in.fail("pixel data for another film size");
    for (const PixelState& p : px)
      if (!(p.R >= 0.f) || !std::isfinite(p.R)) in.fail("a pixel radius of " + std::to_string(p.R));
    pixels_ = std::move(px);
    first_ = std::move(first);
    alpha_sum_ = std::move(alpha);
    rays_ = in.get<uint64_t>("rays");
  }
  in.expect_end();
}

// Camera paths of one tile: the pass's sample of each pixel through specular lobes to its first
// non-specular hit. Emission on the way and one light sample there (light sampling alone, no MIS:
// the path stops, so no BSDF sample could find the light) go to the pixel's sums.
std::vector<uint8_t> SppmIntegrator::visible_task(const world::World& w, uint32_t pass, uint32_t task) const {
  const int x0 = int(task % uint32_t(tiles_x_)) * kTile, y0 = int(task / uint32_t(tiles_x_)) * kTile;
  const int x1 = std::min(width_, x0 + kTile), y1 = std::min(height_, y0 + kTile);
  sampling::Sampler sampler(w.desc.seed, uint32_t(settings_.passes));
  std::vector<VisibleOut> out;
  out.reserve(size_t(x1 - x0) * size_t(y1 - y0));
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      out.emplace_back();
      VisibleOut& o = out.back();
      std::memset(static_cast<void*>(&o), 0, sizeof o);
      o.pixel = uint32_t(y) * uint32_t(width_) + uint32_t(x);
      o.vp = VisiblePoint{};
      sampler.start(IVec2(x, y), pass);
      float fw = 1.f;
      intersect::Ray ray = w.camera.generate(filter_.sample_film(x, y, sampler.get_pixel_2d(), &fw));
      Color beta(fw);
      uint64_t rays = 0;
      for (int depth = 0; depth < settings_.max_depth; ++depth) {
        intersect::Hit hit;
        ++rays;
        if (!w.intersector->intersect(ray, hit)) {
          for (int li : w.lights.escaped_lights()) {
            const Color Le = beta * w.lights.escaped_Le(w.lights[size_t(li)], ray.d);
            if (is_finite(Le)) (depth == 0 ? o.emission : o.direct) += Le;
          }
          break;
        }
        world::SurfaceInteraction si = w.interaction(ray, hit);
        const Vec3 wo = -ray.d;
        const pbs::CompiledMaterial& mat = *si.material;
        pbs::ShadingPoint sp;
        pbs::CompiledMaterial::Registers regs;
        if (mat.reads_shading_point()) {
          sp = w.shading_point(si, ray, w.camera.cone_spread() * hit.t);
          mat.eval_textures(sp, regs);
        }
        if (si.light >= 0) {
          const Color Le = beta * mat.emission(regs, glm::dot(wo, si.Ng) > 0.f);
          if (is_finite(Le)) (depth == 0 ? o.emission : o.direct) += Le;
        }
        pbs::BSDF bsdf(Frame(si.N), si.Ng);
        mat.build_bsdf(sp, regs, bsdf);
        if (depth == 0) {
          o.hit = true;
          o.alpha = 1.f;
          o.depth = w.camera.depth_of(si.P);
          o.P = si.P;
          o.N = si.N;
          o.albedo = bsdf.albedo();
          o.object_id = si.object_id;
          o.material_id = si.material_id;
        }
        if (bsdf.lobe_count() == 0) break;
        if (bsdf.has_non_specular()) {
          DirectSample d = sample_direct(w, si, bsdf, wo, sampler.get_2d(), rays, 1.f, false);
          if (d.valid && is_finite(d.L)) o.direct += beta * d.L;
          o.vp.P = si.P;
          o.vp.wo = wo;
          o.vp.beta = beta;
          o.vp.bsdf = bsdf;
          o.vp.valid = true;
          break;
        }
        const float uc = sampler.get_1d();
        const Vec2 u = sampler.get_2d();
        auto bs = bsdf.sample(wo, uc, u, pbs::TransportMode::radiance);
        if (!bs || is_black(bs->weight)) break;
        beta *= bs->weight;
        ray = w.spawn(si.P, si.Ng, bs->wi);
      }
      o.rays = rays;
    }
  return to_bytes(out, 0);
}

void SppmIntegrator::visible_finish(std::vector<std::vector<uint8_t>> results) {
  for (VisiblePoint& vp : points_) vp.valid = false;
  for (const std::vector<uint8_t>& r : results) {
    uint64_t head = 0;
    for (const VisibleOut& o : from_bytes<VisibleOut>(r, &head)) {
      PixelState& px = pixels_[o.pixel];
      px.emission += o.emission;
      px.direct += o.direct;
      alpha_sum_[o.pixel] += o.alpha;
      rays_ += o.rays;
      points_[o.pixel] = o.vp;
      if (passes_done_ == 0) first_[o.pixel] = FirstHit{o.hit, o.depth, o.P, o.N, o.albedo, o.object_id, o.material_id};
    }
  }
  build_grid();
}

// The visible points of pass passes_done_ (after the first), traced here rather than as a pass of
// tasks: every process that runs the pass's photon tasks needs all of them, and traces them itself
// from the radii (restore_prepared_state), so tasks would only send them back to this process
// (about 640 bytes a pixel). Tiles in parallel on `threads`, merged in tile order as the tasks'
// results are.
void SppmIntegrator::trace_visible(const world::World& w, int threads) {
  const int tiles = tiles_x_ * tiles_y_;
  std::vector<std::vector<uint8_t>> results(static_cast<size_t>(tiles));
  parallel_chunks(tiles, 1, threads, [&](int begin, int end) {
    for (int t = begin; t < end; ++t) results[size_t(t)] = visible_task(w, uint32_t(passes_done_), uint32_t(t));
  });
  visible_finish(std::move(results));
}

// The grid of this pass's visible points.
void SppmIntegrator::build_grid() {
  auto g = std::make_shared<Grid>();
  Bounds3 b;
  float r_max = 0.f;
  uint32_t count = 0;
  for (size_t i = 0; i < points_.size(); ++i)
    if (points_[i].valid) {
      b.lo = glm::min(b.lo, points_[i].P - Vec3(pixels_[i].R));
      b.hi = glm::max(b.hi, points_[i].P + Vec3(pixels_[i].R));
      r_max = std::max(r_max, pixels_[i].R);
      ++count;
    }
  uint32_t size = 1;
  while (size < 2 * count) size <<= 1;
  g->mask = size - 1;
  g->start.assign(size_t(size) + 1, 0);
  if (count > 0) {
    g->lo = b.lo;
    g->hi = b.hi;
    // Cells as wide as the largest radius, but no more than 2^24 of them along an axis (the cell
    // coordinates stay far inside an int).
    const float extent = std::max({b.hi.x - b.lo.x, b.hi.y - b.lo.y, b.hi.z - b.lo.z});
    g->inv_cell = std::min(1.f / r_max, 16777216.f / std::max(extent, 1e-30f));
    auto for_cells = [&](size_t i, auto&& fn) {
      const Vec3 lo = points_[i].P - Vec3(pixels_[i].R), hi = points_[i].P + Vec3(pixels_[i].R);
      for (int z = g->cell(lo.z, g->lo.z); z <= g->cell(hi.z, g->lo.z); ++z)
        for (int y = g->cell(lo.y, g->lo.y); y <= g->cell(hi.y, g->lo.y); ++y)
          for (int x = g->cell(lo.x, g->lo.x); x <= g->cell(hi.x, g->lo.x); ++x) fn(g->slot(x, y, z));
    };
    for (size_t i = 0; i < points_.size(); ++i)
      if (points_[i].valid) for_cells(i, [&](uint32_t s) { ++g->start[s + 1]; });
    for (uint32_t s = 0; s < size; ++s) g->start[s + 1] += g->start[s];
    g->items.resize(g->start[size]);
    std::vector<uint32_t> fill(g->start.begin(), g->start.end() - 1);
    for (size_t i = 0; i < points_.size(); ++i)
      if (points_[i].valid) for_cells(i, [&](uint32_t s) { g->items[fill[s]++] = uint32_t(i); });
  }
  grid_ = std::move(g);
}

// One batch of a pass's photon paths. Every hit after the first adds f(wo, wi) Φ (times the camera
// throughput) to each visible point whose radius reaches it; the first hit is direct light, which
// the visible points sampled themselves.
std::vector<uint8_t> SppmIntegrator::photon_task(const world::World& w, uint32_t pass, uint32_t task) const {
  std::vector<PhotonSum> sums;
  uint64_t rays = 0;
  const Grid& g = *grid_;
  const uint64_t first = uint64_t(task) * kPathsPerBatch;
  const uint32_t n = uint32_t(std::min<uint64_t>(kPathsPerBatch, uint64_t(settings_.photons_per_pass) - first));
  if (w.lights.size() == 0 || g.items.empty()) return to_bytes(sums, rays);
  sampling::Sampler sampler(w.desc.seed, kPathsPerBatch);
  for (uint32_t path = 0; path < n; ++path) {
    sampler.start(IVec2(int(task), kPhotonRow - int(pass)), path);
    rays += photon::trace_photon_path(w, sampler, settings_.max_depth, [&](const photon::PhotonHit& h) {
      if (h.depth == 0) return true;
      const Vec3& P = h.si.P;
      if (glm::any(glm::lessThan(P, g.lo)) || glm::any(glm::greaterThan(P, g.hi))) return true;
      const uint32_t s = g.slot(g.cell(P.x, g.lo.x), g.cell(P.y, g.lo.y), g.cell(P.z, g.lo.z));
      for (uint32_t k = g.start[s]; k < g.start[s + 1]; ++k) {
        const uint32_t i = g.items[k];
        const VisiblePoint& vp = points_[i];
        const Vec3 d = vp.P - P;
        const float R = pixels_[i].R;
        if (glm::dot(d, d) > R * R) continue;
        const Color phi = vp.beta * vp.bsdf.f(vp.wo, h.wo) * h.flux;
        if (is_finite(phi)) sums.push_back({i, 1, phi});
      }
      return true;
    });
  }
  // One entry per pixel, summed in the order the photons came (the same for any thread count).
  std::stable_sort(sums.begin(), sums.end(), [](const PhotonSum& a, const PhotonSum& b) { return a.pixel < b.pixel; });
  size_t m = 0;
  for (size_t k = 0; k < sums.size(); ++k) {
    if (m > 0 && sums[m - 1].pixel == sums[k].pixel) {
      sums[m - 1].phi += sums[k].phi;
      sums[m - 1].M += sums[k].M;
    } else {
      sums[m++] = sums[k];
    }
  }
  sums.resize(m);
  return to_bytes(sums, rays);
}

// Hachisuka & Jensen 2009, eq. 7-11 (in pbrt-v3's form): with M new photons of flux Φ in radius R,
// N' = N + αM, R' = R √(N' / (N + M)), τ' = (τ + Φ) (R' / R)².
void SppmIntegrator::photon_finish(std::vector<std::vector<uint8_t>> results) {
  std::vector<Color> phi(pixels_.size(), Color(0.f));
  std::vector<uint32_t> M(pixels_.size(), 0);
  for (const std::vector<uint8_t>& r : results) {
    uint64_t rays = 0;
    for (const PhotonSum& s : from_bytes<PhotonSum>(r, &rays)) {
      phi[s.pixel] += s.phi;
      M[s.pixel] += s.M;
    }
    rays_ += rays;
  }
  const double alpha = settings_.alpha;
  for (size_t i = 0; i < pixels_.size(); ++i) {
    if (M[i] == 0) continue;
    PixelState& px = pixels_[i];
    const double N_new = px.N + alpha * double(M[i]);
    const float R_new = px.R * float(std::sqrt(N_new / (px.N + double(M[i]))));
    const float shrink = (R_new / px.R) * (R_new / px.R);
    px.tau = (px.tau + phi[i]) * shrink;
    px.N = N_new;
    px.R = R_new;
  }
  ++passes_done_;
}

void SppmIntegrator::render_tile(const world::World& w, const Tile& tile, TileOutput& out) const {
  if (tile.sample_begin > 0) return;  // the passes made one estimate per pixel, written once
  NYTR_CHECK(passes_done_ == settings_.passes);
  (void)w;
  const double P = double(passes_done_);
  const double photons = P * double(settings_.photons_per_pass);
  for (int y = tile.y0; y < tile.y1; ++y)
    for (int x = tile.x0; x < tile.x1; ++x) {
      const size_t i = size_t(y) * size_t(width_) + size_t(x);
      const PixelState& px = pixels_[i];
      const FirstHit& f = first_[i];
      film::SampleRecord rec;
      rec.emission = px.emission / float(P);
      rec.direct = px.direct / float(P);
      rec.indirect = px.tau / float(photons * kPi * double(px.R) * double(px.R));
      rec.L = rec.emission + rec.direct + rec.indirect;
      rec.alpha = alpha_sum_[i] / float(P);
      rec.hit = f.hit;
      rec.depth = f.depth;
      rec.P = f.P;
      rec.N = f.N;
      rec.albedo = f.albedo;
      rec.object_id = f.object_id;
      rec.material_id = f.material_id;
      out.film.add_sample(x, y, rec);
      out.stats.camera_samples += uint64_t(passes_done_);
    }
  if (tile.x0 == 0 && tile.y0 == 0) out.stats.rays += rays_;  // every pass's rays, counted once
}

}  // namespace nytr::integrators::sppm
