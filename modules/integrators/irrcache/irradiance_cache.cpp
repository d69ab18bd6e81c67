#include "integrators/irrcache/irradiance_cache.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <set>

#include "core/check.h"
#include "core/error.h"
#include "core/file.h"
#include "core/log.h"
#include "film/film.h"
#include "geometry/nyg.h"
#include "heightmap/nyh.h"
#include "integrators/direct.h"
#include "integrators/photon/photon_map.h"
#include "integrators/prepared_state.h"
#include "integrators/primary_hit.h"
#include "integrators/pt/path_tracer.h"
#include "pbs/graph.h"
#include "polatsk/pool.h"
#include "sampling/hash.h"
#include "sampling/sampler.h"
#include "sampling/warps.h"
#include "scene/params.h"
#include "scene/remote.h"

namespace nytr::integrators::irrcache {

// ---- Terminal estimators ---------------------------------------------------------------------

Color PathTraceEstimator::incident(const world::World& w, const intersect::Ray& ray, uint32_t query, float* dist,
                                   uint64_t& rays) const {
  intersect::Hit hit;
  ++rays;
  *dist = w.intersector->intersect(ray, hit) ? hit.t : kInfinity;
  if (std::isinf(*dist)) return Color(0.f);  // the environment is direct light
  // Gather rays leave a diffuse bounce: their texture lookups are blurred like the path tracer's.
  RadianceEstimate e = make_path_tracer_query(w)->radiance(ray.o, ray.d, 0.f, 0.1f, query, samples_);
  rays += e.rays;
  return glm::max(e.L - e.emission, Color(0.f));
}

PhotonGatherEstimator::PhotonGatherEstimator(const world::World& w, photons::PhotonTree global, int k, float max_radius,
                                             bool cone, std::vector<photons::Photon> owned,
                                             std::unique_ptr<photons::PhotonMapFile> file)
    : world_(&w),
      owned_(std::move(owned)),
      file_(std::move(file)),
      global_(global),
      k_(k),
      max_radius_(max_radius),
      cone_(cone) {}

RadianceEstimate PhotonGatherEstimator::trace(const intersect::Ray& first, uint32_t query, float* dist) const {
  const world::World& w = *world_;
  RadianceEstimate e;
  *dist = kInfinity;
  intersect::Ray ray = first;
  Color beta(1.f);
  sampling::Sampler sampler(w.desc.seed, 1u);
  sampler.start(IVec2(int(query & 0x7fffffffu), -3), 0u);  // row -3: the specular choices of gather rays
  for (int depth = 0; depth <= 8; ++depth) {
    intersect::Hit hit;
    ++e.rays;
    if (!w.intersector->intersect(ray, hit)) {
      if (depth > 0)  // the environment seen through a mirror is light the record's direct term misses
        for (int li : w.lights.escaped_lights()) e.L += beta * w.lights.escaped_Le(w.lights[size_t(li)], ray.d);
      break;
    }
    if (depth == 0) {
      *dist = hit.t;
      e.hit = true;
    }
    world::SurfaceInteraction si = w.interaction(ray, hit);
    const pbs::CompiledMaterial& mat = *si.material;
    pbs::ShadingPoint sp;
    pbs::CompiledMaterial::Registers regs;
    if (mat.reads_shading_point()) {
      sp = w.shading_point(si, ray, 0.1f * hit.t);  // a diffuse bounce's blur, as the path estimator's
      mat.eval_textures(sp, regs);
    }
    if (si.light >= 0) {
      const Color Le = beta * mat.emission(regs, glm::dot(-ray.d, si.Ng) > 0.f);
      e.L += Le;
      if (depth == 0) e.emission += Le;
    }
    pbs::BSDF bsdf(Frame(si.N), si.Ng);
    mat.build_bsdf(sp, regs, bsdf);
    if (bsdf.lobe_count() == 0) break;
    if (bsdf.has_non_specular()) {
      const Color Lr = beta * photon::radiance_estimate(global_, si.P, si.N, -ray.d, bsdf, k_, max_radius_, cone_);
      e.L += Lr;
      e.indirect += Lr;  // direct and indirect light at the hit are not told apart
      break;
    }
    const float uc = sampler.get_1d();
    const Vec2 u = sampler.get_2d();
    auto bs = bsdf.sample(-ray.d, uc, u, pbs::TransportMode::radiance);
    if (!bs || is_black(bs->weight)) break;
    beta *= bs->weight;
    ray = w.spawn(si.P, si.Ng, bs->wi);
  }
  return e;
}

Color PhotonGatherEstimator::incident(const world::World& w, const intersect::Ray& ray, uint32_t query, float* dist,
                                      uint64_t& rays) const {
  (void)w;
  RadianceEstimate e = trace(ray, query, dist);
  rays += e.rays;
  return glm::max(e.L - e.emission, Color(0.f));
}

RadianceEstimate PhotonGatherEstimator::radiance(const Vec3& x, const Vec3& omega, float cone_width, float cone_spread,
                                                 uint32_t query, uint32_t samples) const {
  (void)cone_width;
  (void)cone_spread;
  (void)samples;  // the density estimate is one lookup; more samples would repeat it
  float dist;
  intersect::Ray ray;
  ray.o = x;
  ray.d = omega;
  return trace(ray, query, &dist);
}

RadianceEstimate PhotonGatherEstimator::irradiance(const Vec3& x, const Vec3& n, uint32_t query,
                                                   uint32_t samples) const {
  (void)query;
  (void)samples;
  thread_local std::vector<photons::Neighbour> nb;
  RadianceEstimate e;
  global_.k_nearest(x, size_t(k_), max_radius_ * max_radius_, nb);
  if (nb.empty()) return e;
  const float r2 = nb.size() < size_t(k_) ? max_radius_ * max_radius_ : std::max(nb.back().dist2, 1e-12f);
  const float r = std::sqrt(r2);
  constexpr float kCone = 1.1f;  // Jensen 2001, §7.2, as photon::radiance_estimate
  Color sum(0.f);
  for (const photons::Neighbour& q : nb) {
    const photons::Photon& ph = global_[q.index];
    if (glm::dot(ph.direction(), n) <= 0.f) continue;
    sum += cone_ ? ph.flux() * (1.f - std::sqrt(q.dist2) / (kCone * r)) : ph.flux();
  }
  const float norm = kPi * r2 * (cone_ ? 1.f - 2.f / (3.f * kCone) : 1.f);
  e.L = e.indirect = sum / norm;
  e.hit = true;
  return e;
}

std::unique_ptr<TerminalEstimator> make_estimator(const world::World& w, const CacheSettings& s, int threads) {
  if (s.estimator == "path") return std::make_unique<PathTraceEstimator>(uint32_t(s.estimator_samples));
  if (s.estimator != "photons")
    throw UsageError("unknown terminal estimator '" + s.estimator + "'; valid estimators: path, photons");
  const float radius = s.max_radius > 0.f ? s.max_radius : 0.05f * w.lights.scene_radius();
  if (!s.photons.empty()) {
    const std::string path = resolve_path(w.desc.base_dir, s.photons);
    auto file = std::make_unique<photons::PhotonMapFile>(photons::PhotonMapFile::open(path));
    file->require_scene(scene_key(w));
    const photons::PhotonTree tree = file->global();
    if (tree.size() == 0)
      throw InputError(path, "global map", "no global photons: the irradiance cache's final gather reads that map");
    log::debug("irradiance cache: final gathering over " + std::to_string(tree.size()) + " photons of " + path);
    return std::make_unique<PhotonGatherEstimator>(w, tree, s.k, radius, s.cone, std::vector<photons::Photon>{},
                                                   std::move(file));
  }
  photon::ShootSettings shoot;
  shoot.global_photons = s.global_photons;
  shoot.caustic_photons = 0;  // the cache reads the global map only
  std::vector<photons::Photon> global, caustic;
  photon::ShootStats st;
  photon::shoot(w, shoot, threads, &global, &caustic, &st);
  if (global.empty())
    throw InputError(w.desc.file, "/integrator/indirect/estimator",
                     "no photon reached a non-specular surface: final gathering has nothing to read");
  log::info("irradiance cache: " + std::to_string(global.size()) + " photons shot for final gathering (" +
            std::to_string(st.seconds) + " s)");
  const photons::PhotonTree tree(global.data(), global.size());  // the buffer moves with the vector
  return std::make_unique<PhotonGatherEstimator>(w, tree, s.k, radius, s.cone, std::move(global));
}

// ---- Settings --------------------------------------------------------------------------------

nlohmann::json CacheSettings::to_json() const {
  nlohmann::json j = {{"accuracy", accuracy},
                      {"theta_samples", theta_samples},
                      {"estimator", estimator},
                      {"estimator_samples", estimator_samples},
                      {"min_spacing_px", min_spacing_px},
                      {"max_spacing_px", max_spacing_px},
                      {"coarse_step_px", coarse_step_px},
                      {"fine_step_px", fine_step_px},
                      {"gradients", gradients}};
  if (estimator == "photons") {
    j["k"] = k;
    j["max_radius"] = max_radius;
    j["density_filter"] = cone ? "cone" : "box";
    if (photons.empty())
      j["global_photons"] = global_photons;
    else
      j["photons"] = photons;
  }
  return j;
}

CacheSettings parse_cache_settings(const nlohmann::json& block, const std::string& file, const std::string& path) {
  CacheSettings s;
  if (block.is_null()) return s;
  if (!block.is_object()) throw InputError(file, path, "expected an object");
  scene::Params p(block, file, path);
  if (p.has("type") && p.get_string("type") != "irradiance_cache")
    p.fail("type", "the irrcache integrator's indirect module is \"irradiance_cache\"");
  if (p.has("file")) (void)p.get_string("file");  // read by the integrator
  s.accuracy = p.get_float("accuracy", s.accuracy, 0.01f, 4.f);
  s.theta_samples = p.get_int("theta_samples", s.theta_samples, 2, 256);
  // A photon file alone chooses final gathering; with "estimator": "path" it is a contradiction.
  s.photons = p.get_string("photons", "");
  s.estimator = p.get_string("estimator", s.photons.empty() ? s.estimator : "photons");
  if (s.estimator != "path" && s.estimator != "photons")
    p.fail("estimator", "unknown terminal estimator '" + s.estimator + "' (valid: path, photons)");
  if (!s.photons.empty() && s.estimator != "photons")
    p.fail("photons", "a photon map is read by the \"photons\" estimator, not \"" + s.estimator + "\"");
  s.k = p.get_int("k", s.k, 1, 100000);
  s.max_radius = p.get_float("max_radius", s.max_radius, 0.f, 1e30f);
  const std::string filter = p.get_string("density_filter", "cone");
  if (filter != "cone" && filter != "box") p.fail("density_filter", "expected \"cone\" or \"box\"");
  s.cone = filter == "cone";
  s.global_photons = uint64_t(p.get_int("global_photons", int(s.global_photons), 1, 1 << 30));
  s.estimator_samples = p.get_int("estimator_samples", s.estimator_samples, 1, 4096);
  s.min_spacing_px = p.get_float("min_spacing_px", s.min_spacing_px, 0.f, 1e6f);
  s.max_spacing_px = p.get_float("max_spacing_px", s.max_spacing_px, s.min_spacing_px, 1e6f);
  s.coarse_step_px = p.get_int("coarse_step_px", s.coarse_step_px, 1, 4096);
  s.fine_step_px = p.get_int("fine_step_px", s.fine_step_px, 1, s.coarse_step_px);
  s.gradients = p.get_bool("gradients", s.gradients);
  p.report_unused();
  return s;
}

// ---- One record ------------------------------------------------------------------------------

Record compute_record(const world::World& w, const TerminalEstimator& est, const Vec3& p, const Vec3& n,
                      float footprint, uint32_t index, const CacheSettings& s, uint64_t& rays) {
  const int M = s.theta_samples, N = std::max(3, int(std::lround(kPi * float(M))));
  const Frame frame(n);
  std::vector<Color> L(size_t(M) * N);
  std::vector<float> r(size_t(M) * N);
  std::vector<float> theta(size_t(M) * N);
  sampling::Sampler sampler(w.desc.seed, uint32_t(M * N));
  Color sum(0.f);
  double inv_r_sum = 0.0;
  for (int j = 0; j < M; ++j)
    for (int k = 0; k < N; ++k) {
      const size_t c = size_t(j) * N + k;
      // Gather rays number their own "pixels" (row -2): independent of camera samples and light queries.
      sampler.start(IVec2(int(index & 0x7fffffffu), -2), uint32_t(c));
      const Vec2 u = sampler.get_2d();
      const float sin2 = (float(j) + u.x) / float(M);  // cosine-weighted strata: equal projected solid angle
      const float th = std::asin(std::sqrt(sin2)), ph = 2.f * kPi * (float(k) + u.y) / float(N);
      theta[c] = th;
      const Vec3 d = frame.to_world(Vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)));
      const uint32_t query = uint32_t(sampling::hash(uint64_t(index), uint64_t(c)) & 0x7fffffffu);
      float dist = kInfinity;
      L[c] = est.incident(w, w.spawn(p, n, d), query, &dist, rays);
      r[c] = dist;
      sum += L[c];
      if (std::isfinite(dist) && dist > 0.f) inv_r_sum += 1.0 / double(dist);
    }
  Record rec{};
  const float cell = kPi / float(M * N);  // projected solid angle of one stratum
  const Color E = sum * cell;
  // Gradients in the local frame (z = n). Derivation and references in README.md.
  Vec3 rot[3] = {Vec3(0.f), Vec3(0.f), Vec3(0.f)}, trans[3] = {Vec3(0.f), Vec3(0.f), Vec3(0.f)};
  for (int k = 0; k < N; ++k) {
    const float phc = 2.f * kPi * (float(k) + 0.5f) / float(N), phb = 2.f * kPi * float(k) / float(N);
    const Vec3 uk(std::cos(phc), std::sin(phc), 0.f), vk(-std::sin(phc), std::cos(phc), 0.f);
    const Vec3 vb(-std::sin(phb), std::cos(phb), 0.f);
    const int kp = (k + N - 1) % N;
    for (int j = 0; j < M; ++j) {
      const size_t c = size_t(j) * N + k;
      const float tan_t = std::tan(theta[c]);
      for (int ch = 0; ch < 3; ++ch) rot[ch] += vk * (cell * tan_t * L[c][ch]);
      const float s_lo = std::sqrt(float(j) / float(M)), s_hi = std::sqrt(float(j + 1) / float(M));
      // Across the θ wall below row j (at sin θ⁻ = s_lo): rows j − 1 and j.
      if (j > 0) {
        const size_t b = size_t(j - 1) * N + k;
        const float rm = std::min(r[c], r[b]);
        if (std::isfinite(rm) && rm > 0.f) {
          const float cos2 = 1.f - s_lo * s_lo;
          const float g = (2.f * kPi / float(N)) * s_lo * cos2 / rm;
          for (int ch = 0; ch < 3; ++ch) trans[ch] += uk * (g * (L[c][ch] - L[b][ch]));
        }
      }
      // Across the φ wall before cell k: cells k − 1 and k of row j.
      const size_t a = size_t(j) * N + kp;
      const float rm = std::min(r[c], r[a]);
      if (std::isfinite(rm) && rm > 0.f) {
        const float g = (s_hi - s_lo) / rm;
        for (int ch = 0; ch < 3; ++ch) trans[ch] += vb * (g * (L[c][ch] - L[a][ch]));
      }
    }
  }
  float R = inv_r_sum > 0.0 ? float(double(M * N) / inv_r_sum) : kInfinity;
  // The gradient limit: a record does not extrapolate further than its own irradiance's size.
  Vec3 tl = 0.2126f * trans[0] + 0.7152f * trans[1] + 0.0722f * trans[2];
  const float gl = glm::length(tl);
  if (gl > 0.f && luminance(E) > 0.f) R = std::min(R, luminance(E) / gl);
  R = std::clamp(R, std::max(1e-6f, s.min_spacing_px * footprint), std::max(1e-6f, s.max_spacing_px * footprint));
  for (int i = 0; i < 3; ++i) {
    rec.p[i] = p[i];
    rec.n[i] = n[i];
    rec.E[i] = std::max(0.f, E[i]);
  }
  rec.radius = R;
  for (int ch = 0; ch < 3; ++ch) {
    const Vec3 rw = frame.to_world(rot[ch]), tw = frame.to_world(trans[ch]);
    for (int i = 0; i < 3; ++i) {
      rec.rot[ch][i] = s.gradients ? rw[i] : 0.f;
      rec.trans[ch][i] = s.gradients ? tw[i] : 0.f;
    }
  }
  return rec;
}

// ---- Interpolation ---------------------------------------------------------------------------

float ward_weight(const Record& r, const Vec3& p, const Vec3& n) {
  const Vec3 d = p - r.position();
  const Vec3 rn = r.normal();
  // Ward 1988: a record in front of p (d·(n + n_i)/2 < 0) sees a different part of the scene.
  if (glm::dot(d, 0.5f * (n + rn)) < -0.05f * r.radius) return 0.f;
  const float c = glm::dot(n, rn);
  if (c <= 0.f) return 0.f;
  const float e = glm::length(d) / r.radius + std::sqrt(std::max(0.f, 1.f - c));
  return e > 0.f ? 1.f / e : kInfinity;
}

Color extrapolate(const Record& r, const Vec3& p, const Vec3& n) {
  const Vec3 axis = glm::cross(r.normal(), n), d = p - r.position();
  Color E = r.irradiance();
  for (int c = 0; c < 3; ++c) E[c] += glm::dot(axis, r.rot_gradient(c)) + glm::dot(d, r.trans_gradient(c));
  return glm::max(E, Color(0.f));
}

IrradianceCache::IrradianceCache(std::vector<Record> records, float max_accuracy)
    : records_(std::move(records)), max_accuracy_(max_accuracy) {
  build();
}

void IrradianceCache::add(const std::vector<Record>& records) {
  records_.insert(records_.end(), records.begin(), records.end());
  build();
}

// The grid: bounds of the records' centres, cells of edge h, each record in the cells its sphere
// of radius max_accuracy · R touches (clamped to the grid: a lookup outside is clamped the same way,
// and clamping is monotone, so it still meets every sphere that contains it). h starts at twice
// the median sphere radius (a typical sphere touches 2³ cells) and doubles while the grid would
// hold more than 2²¹ cells or 32 references per record.
void IrradianceCache::build() {
  cell_start_.clear();
  probes_.clear();
  dims_ = glm::ivec3(0);
  if (records_.empty()) return;
  const size_t n = records_.size();
  Bounds3 b;
  std::vector<float> radii(n);
  for (size_t i = 0; i < n; ++i) {
    b.extend(records_[i].position());
    radii[i] = max_accuracy_ * std::min(records_[i].radius, 1e30f);
  }
  std::vector<float> sorted = radii;
  std::nth_element(sorted.begin(), sorted.begin() + long(n / 2), sorted.end());
  const Vec3 extent = b.extent();
  float h = std::max({2.f * sorted[n / 2], 1e-3f * max_component(extent), 1e-6f});
  auto range = [&](size_t i, const glm::ivec3& dims, float inv, glm::ivec3* lo, glm::ivec3* hi) {
    const Vec3 c = records_[i].position();
    for (int k = 0; k < 3; ++k) {
      const float l = (c[k] - radii[i] - b.lo[k]) * inv, u = (c[k] + radii[i] - b.lo[k]) * inv;
      (*lo)[k] = int(std::clamp(std::floor(l), 0.f, float(dims[k] - 1)));
      (*hi)[k] = int(std::clamp(std::floor(u), 0.f, float(dims[k] - 1)));
    }
  };
  glm::ivec3 dims;
  for (;;) {
    for (int k = 0; k < 3; ++k) dims[k] = std::max(1, int(std::ceil(extent[k] / h)) + (extent[k] > 0.f ? 0 : 1));
    const double cells = double(dims.x) * dims.y * dims.z;
    double refs = 0;
    if (cells <= double(1 << 21)) {
      for (size_t i = 0; i < n; ++i) {
        glm::ivec3 lo, hi;
        range(i, dims, 1.f / h, &lo, &hi);
        refs += double(hi.x - lo.x + 1) * (hi.y - lo.y + 1) * (hi.z - lo.z + 1);
      }
      if (refs <= 32.0 * double(n) + 4096.0) break;
    }
    h *= 2.f;
  }
  lo_ = b.lo;
  inv_cell_ = 1.f / h;
  dims_ = dims;
  const size_t cells = size_t(dims.x) * dims.y * dims.z;
  cell_start_.assign(cells + 1, 0);
  auto each_cell = [&](size_t i, auto&& fn) {
    glm::ivec3 lo, hi;
    range(i, dims, inv_cell_, &lo, &hi);
    for (int z = lo.z; z <= hi.z; ++z)
      for (int y = lo.y; y <= hi.y; ++y)
        for (int x = lo.x; x <= hi.x; ++x) fn((size_t(z) * dims.y + y) * dims.x + x);
  };
  for (size_t i = 0; i < n; ++i) each_cell(i, [&](size_t c) { ++cell_start_[c + 1]; });
  for (size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  probes_.resize(cell_start_[cells]);
  std::vector<uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (size_t i = 0; i < n; ++i) {
    const Record& r = records_[i];
    const Probe pr{{r.p[0], r.p[1], r.p[2]}, r.radius * r.radius, {r.n[0], r.n[1], r.n[2]}, uint32_t(i)};
    each_cell(i, [&](size_t c) { probes_[fill[c]++] = pr; });  // index order within each cell
  }
}

glm::ivec3 IrradianceCache::cell_of(const Vec3& p) const {
  glm::ivec3 c;
  for (int k = 0; k < 3; ++k) c[k] = int(std::clamp(std::floor((p[k] - lo_[k]) * inv_cell_), 0.f, float(dims_[k] - 1)));
  return c;
}

// Calls fn(record index, Ward weight) for each record whose weight at (p, n) exceeds 1/a, in index
// order (so the sums are the same whatever the cell). Only the cheap sphere test |p − p_i|² < a² R²
// touches records that cannot count.
template <class F>
void IrradianceCache::candidates(const Vec3& p, float a, F&& fn) const {
  if (records_.empty()) return;
  const float threshold = 1.f / a, a2 = a * a;
  if (a > max_accuracy_) {  // the grid's spheres are too small for this accuracy: every record
    for (uint32_t i = 0; i < records_.size(); ++i) fn(i, threshold);
    return;
  }
  const glm::ivec3 c = cell_of(p);
  const size_t cell = (size_t(c.z) * dims_.y + c.y) * dims_.x + c.x;
  for (uint32_t k = cell_start_[cell], e = cell_start_[cell + 1]; k < e; ++k) {
    const Probe& pr = probes_[k];
    const float dx = p.x - pr.p[0], dy = p.y - pr.p[1], dz = p.z - pr.p[2];
    if (!(dx * dx + dy * dy + dz * dz < a2 * pr.r2)) continue;
    fn(pr.index, threshold);
  }
}

bool IrradianceCache::interpolate(const Vec3& p, const Vec3& n, float a, bool gradients, Color* E,
                                  float* weight_sum) const {
  Color sum(0.f);
  float wsum = 0.f;
  candidates(p, a, [&](uint32_t i, float threshold) {
    const Record& r = records_[i];
    const float wgt = ward_weight(r, p, n);
    if (!(wgt > threshold)) return;
    const float wc = std::min(wgt, 1e6f);
    sum += wc * (gradients ? extrapolate(r, p, n) : r.irradiance());
    wsum += wc;
  });
  if (weight_sum) *weight_sum = wsum;
  if (!(wsum > 0.f)) return false;
  *E = sum / wsum;
  return true;
}

// Two influences overlap when |p_i − p_j| ≤ a (R_i + R_j): some point q lies in both spheres, q is
// in a cell both spheres touch, so the cells of sphere i's box hold every such j (for a ≤ the grid's
// accuracy; beyond it every pair is tested). R_i's test uses its value before this record's clamping,
// so the result does not depend on the order its neighbours are met in.
void IrradianceCache::clamp_neighbours(float a) {
  bool changed = false;
  const size_t n = records_.size();
  std::vector<uint32_t> seen(n, UINT32_MAX);
  for (uint32_t i = 0; i < n; ++i) {
    const Vec3 pi = records_[i].position();
    const float Ri = records_[i].radius;
    float R = Ri;
    auto consider = [&](uint32_t j) {
      if (j == i || seen[j] == i) return;
      seen[j] = i;
      const float d = glm::length(records_[j].position() - pi);
      if (d > a * (Ri + records_[j].radius)) return;  // influences do not overlap
      R = std::min(R, records_[j].radius + d);
    };
    if (a > max_accuracy_ || dims_.x == 0) {
      for (uint32_t j = 0; j < n; ++j) consider(j);
    } else {
      const float ext = a * std::min(Ri, 1e30f);
      const glm::ivec3 lo = cell_of(pi - Vec3(ext)), hi = cell_of(pi + Vec3(ext));
      for (int z = lo.z; z <= hi.z; ++z)
        for (int y = lo.y; y <= hi.y; ++y)
          for (int x = lo.x; x <= hi.x; ++x) {
            const size_t cell = (size_t(z) * dims_.y + y) * dims_.x + x;
            for (uint32_t k = cell_start_[cell], e = cell_start_[cell + 1]; k < e; ++k) consider(probes_[k].index);
          }
    }
    if (R < Ri) {
      records_[i].radius = R;
      changed = true;
    }
  }
  if (changed) build();
}

// ---- Baking ----------------------------------------------------------------------------------

namespace {

struct RecordArgs {
  polatsk::BlobId job;
  RecordCandidate candidate;
};
static_assert(sizeof(RecordArgs) <= 64);

struct RecordResult {
  Record record;
  uint64_t rays;
};

struct BakeJob {
  const world::World* world;
  std::unique_ptr<world::World> owned;  // on a cluster node: the world rebuilt from the blob
  CacheSettings settings;
  std::unique_ptr<TerminalEstimator> owned_estimator;
  const TerminalEstimator* estimator = nullptr;
};

// On a cluster node: the world as the tool built it, the cache settings and their estimator.
std::shared_ptr<const BakeJob> rebuild_job(polatsk::BlobStore& blobs, const polatsk::BlobStore::Bytes& bytes) {
  scene::RemoteScene remote = scene::rebuild_remote_scene(blobs, bytes, "irrcache.record");
  auto job = std::make_shared<BakeJob>();
  job->settings = parse_cache_settings(remote.extra, remote.desc.file, "/integrator/indirect");
  job->owned = world::build_world(std::move(remote.desc));
  job->world = job->owned.get();
  // A photon file must be readable by the node; without one the node shoots the same photons.
  job->owned_estimator = make_estimator(*job->world, job->settings);
  job->estimator = job->owned_estimator.get();
  return job;
}

std::vector<uint8_t> record_task(polatsk::TaskContext& ctx, const polatsk::TaskArgs& args) {
  RecordArgs a = args.as<RecordArgs>();
  auto job = ctx.blobs().materialise<BakeJob>(
      a.job, [&ctx](const polatsk::BlobStore::Bytes& bytes) { return rebuild_job(ctx.blobs(), bytes); });
  return record_bytes(*job->world, *job->estimator, a.candidate, job->settings);
}

void register_tasks() {
  static const bool once = [] {
    polatsk::register_task("irrcache.record", record_task);
    return true;
  }();
  (void)once;
}

// The first diffuse hit of the camera ray through pixel centre (x, y): position, normal facing the
// viewer, the pixel's footprint there. False when the ray escapes or the surface has no diffuse lobe.
bool camera_point(const world::World& w, float x, float y, Vec3* p, Vec3* n, float* footprint) {
  intersect::Ray ray = w.camera.generate(Vec2(x, y));
  intersect::Hit hit;
  if (!w.intersector->intersect(ray, hit)) return false;
  world::SurfaceInteraction si = w.interaction(ray, hit);
  const pbs::CompiledMaterial& mat = *si.material;
  pbs::ShadingPoint sp;
  pbs::CompiledMaterial::Registers regs;
  if (mat.reads_shading_point()) {
    sp = w.shading_point(si, ray, w.camera.cone_width() + w.camera.cone_spread() * hit.t);
    mat.eval_textures(sp, regs);
  }
  pbs::BSDF bsdf(Frame(si.N), si.Ng);
  mat.build_bsdf(sp, regs, bsdf);
  if (!(bsdf.flags() & pbs::kDiffuse)) return false;
  Vec3 nn = bsdf.frame().n;
  if (glm::dot(nn, -ray.d) < 0.f) nn = -nn;
  *p = si.P;
  *n = nn;
  *footprint = w.camera.cone_width() + w.camera.cone_spread() * hit.t;
  return true;
}

}  // namespace

void register_irrcache_tasks() { register_tasks(); }

std::vector<uint8_t> record_bytes(const world::World& w, const TerminalEstimator& est, const RecordCandidate& c,
                                  const CacheSettings& s) {
  RecordResult out{};
  out.record = compute_record(w, est, Vec3(c.p[0], c.p[1], c.p[2]), Vec3(c.n[0], c.n[1], c.n[2]), c.footprint, c.index,
                              s, out.rays);
  return polatsk::result_of(out);
}

Baking::Baking(const world::World& w, const CacheSettings& s) : cache({}, s.accuracy), w_(&w), settings_(s) {
  for (int step = s.coarse_step_px; step >= s.fine_step_px; step /= 2) steps_.push_back(step);
  if (steps_.empty() || steps_.back() != s.fine_step_px) steps_.push_back(s.fine_step_px);
  find_candidates();
}

// Candidates at pixel centres on a grid of this pass's step whose hit no record covers yet.
void Baking::find_candidates() {
  candidates_.clear();
  if (done()) return;
  const int W = w_->desc.film.width, H = w_->desc.film.height, step = steps_[pass_];
  for (int y = step / 2; y < H; y += step)
    for (int x = step / 2; x < W; x += step) {
      Vec3 p, n;
      float fp;
      ++stats.candidates;
      if (!camera_point(*w_, float(x) + 0.5f, float(y) + 0.5f, &p, &n, &fp)) continue;
      Color E;
      if (cache.interpolate(p, n, settings_.accuracy, false, &E)) continue;
      candidates_.push_back({{p.x, p.y, p.z}, {n.x, n.y, n.z}, fp, uint32_t(cache.size() + candidates_.size())});
    }
}

void Baking::add_records(const std::vector<std::vector<uint8_t>>& results) {
  NYTR_CHECK(!done() && results.size() == candidates_.size());
  std::vector<Record> fresh(results.size());
  for (size_t i = 0; i < results.size(); ++i) {
    const RecordResult r = polatsk::result_as<RecordResult>(results[i]);
    fresh[i] = r.record;
    stats.rays += r.rays;
  }
  cache.add(fresh);  // task order: the same records for any thread count
  cache.clamp_neighbours(settings_.accuracy);
  log::debug("irradiance cache pass " + std::to_string(pass_) + " (step " + std::to_string(steps_[pass_]) +
             " px): " + std::to_string(fresh.size()) + " records, " + std::to_string(cache.size()) + " in all");
  ++stats.passes;
  stats.records = cache.size();
  ++pass_;
  find_candidates();
}

void Baking::restore_pass(size_t pass, std::vector<RecordCandidate> candidates) {
  if (pass >= steps_.size())
    throw RuntimeError("irradiance cache: no placement pass " + std::to_string(pass) + " of " +
                       std::to_string(steps_.size()));
  pass_ = pass;
  candidates_ = std::move(candidates);
}

std::vector<Record> bake(const world::World& w, const CacheSettings& s, int threads, BakeStats* stats,
                         const ProgressFn& progress, const std::string& cluster, const TerminalEstimator* estimator) {
  register_tasks();
  auto t0 = std::chrono::steady_clock::now();
  auto pool = polatsk::make_pool({threads, cluster, nullptr});
  // Locally a key for the pre-seeded job; on a cluster the scene its nodes rebuild.
  const std::string identity =
      cluster.empty() ? "irrcache|" + scene_key(w) + "|" + s.to_json().dump() + "|" + w.desc.document.dump()
                      : scene::remote_scene_blob(w.desc, pool->blobs(), s.to_json());
  polatsk::BlobId id = pool->blobs().put(identity.data(), identity.size());
  auto job = std::make_shared<BakeJob>();
  job->world = &w;
  job->settings = s;
  if (!estimator) job->owned_estimator = make_estimator(w, s, threads);
  job->estimator = estimator ? estimator : job->owned_estimator.get();
  pool->blobs().put_materialised<BakeJob>(id, job);

  Baking baking(w, s);
  while (!baking.done()) {
    std::vector<polatsk::Task> tasks;
    for (const RecordCandidate& c : baking.candidates())
      tasks.push_back({"irrcache.record", polatsk::TaskArgs::of(RecordArgs{id, c})});
    std::vector<std::vector<uint8_t>> results(tasks.size());
    const double base = double(baking.pass()) / double(baking.passes()), span = 1.0 / double(baking.passes());
    polatsk::RunStatus status = pool->run(
        std::move(tasks), [&](polatsk::TaskId tid, std::vector<uint8_t> bytes) { results[tid] = std::move(bytes); },
        [&](double f, const std::string&) { return progress ? progress(base + span * f, "records") : true; });
    if (status == polatsk::RunStatus::cancelled) throw polatsk::Cancelled();
    baking.add_records(results);
  }
  BakeStats st = baking.stats;
  st.records = baking.cache.size();
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (stats) *stats = st;
  return baking.cache.records();
}

namespace {

nlohmann::json light_part(const world::World& w, const scene::MaterialDesc& m) {
  const pbs::Graph g = pbs::Graph::parse(m.tree, m.name, w.desc.file, m.json_path, w.desc.base_dir);
  std::string root = g.output;
  while (g.nodes.at(root).spec->kind == pbs::NodeKind::effector) root = g.nodes.at(root).inputs.at("input").node;
  std::set<std::string> keep;
  std::vector<std::string> stack = {root};
  while (!stack.empty()) {
    const std::string n = stack.back();
    stack.pop_back();
    if (!keep.insert(n).second) continue;
    for (const auto& [param, in] : g.nodes.at(n).inputs)
      if (in.connected) stack.push_back(in.node);
  }
  nlohmann::json out;
  out["nodes"] = nlohmann::json::object();
  for (const std::string& n : keep) out["nodes"][n] = m.tree.at("nodes").at(n);
  out["output"] = root;
  return out;
}

// The files of the key's document by what they hold, not where: a geometry by nothing (its hash is
// in the key already), any other file (a texture, a light's) by the xxHash64 of its bytes, so that a
// cluster node, whose copies of the files live in its cache under other names (scene/remote.h),
// finds the key the tool made the file with. A string that names no file is kept.
void files_by_content(nlohmann::json& j, const std::string& base_dir) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (it.key() == "geometry" && it->is_string()) {
        *it = "";
      } else if (it.key() == "file" && it->is_string()) {
        const std::string path = resolve_path(base_dir, it->get<std::string>());
        if (!std::filesystem::is_regular_file(path)) continue;
        const std::vector<uint8_t> bytes = read_file_bytes(path);
        *it = "xxh64:" + hash_hex(hash_bytes(bytes.data(), bytes.size()));
      } else {
        files_by_content(*it, base_dir);
      }
    }
  } else if (j.is_array()) {
    for (auto& v : j) files_by_content(v, base_dir);
  }
}

}  // namespace

std::string scene_key(const world::World& w) {
  nlohmann::json d = w.desc.document;
  for (const char* k : {"camera", "film", "integrator", "seed", "outputs"}) d.erase(k);
  // The materials by what the light depends on: the nodes reachable from the output through the
  // connections, below any effect nodes (whose light input is followed: they only change what
  // nytr-effect draws, so re-tuning them keeps the photons and the cache), in their document form.
  if (d.contains("materials") && d["materials"].is_object())
    for (const auto& [name, m] : w.desc.materials) d["materials"][name] = light_part(w, m);
  files_by_content(d, w.desc.base_dir);
  std::string s = d.dump();
  for (const auto& g : w.geometry_files) s += "|" + g->source_hash();
  for (const auto& h : w.heightmap_files) s += "|" + h->source_hash();
  return hash_hex(hash_bytes(s.data(), s.size()));
}

// ---- The integrator --------------------------------------------------------------------------

namespace {

const nlohmann::json& indirect_block(const world::World& w) {
  static const nlohmann::json none;
  const nlohmann::json& d = w.desc.document;
  auto it = d.find("integrator");
  if (it == d.end() || !it->is_object()) return none;
  auto ind = it->find("indirect");
  return ind == it->end() ? none : *ind;
}

}  // namespace

void IrradianceCacheIntegrator::attach(const world::World& w) {
  if (made_) return;  // made with its cache
  settings_ = parse_cache_settings(indirect_block(w), w.desc.file, "/integrator/indirect");
  const nlohmann::json& block = indirect_block(w);
  const bool shoots = settings_.estimator == "photons" && settings_.photons.empty();
  if (shoots) {
    // make_estimator would shoot them here; they are the first preparation passes instead.
    photon::ShootSettings shoot;
    shoot.global_photons = settings_.global_photons;
    shoot.caustic_photons = 0;  // the cache reads the global map only
    shooting_ = std::make_unique<photon::Shooting>(shoot);
  } else {
    fallback_ = make_estimator(w, settings_);
  }
  if (block.is_object() && block.contains("file")) {
    const std::string path = resolve_path(w.desc.base_dir, block["file"].get<std::string>());
    irradiance::CacheFile f = irradiance::CacheFile::open(path);
    f.require_scene(scene_key(w));
    cache_ = IrradianceCache(std::vector<Record>(f.records(), f.records() + f.size()), 2.f * settings_.accuracy);
    log::debug("irradiance cache " + path + ": " + std::to_string(cache_.size()) + " records");
    cache_file_ = true;
    stage_ = shoots ? Stage::shooting : Stage::tiles;
  } else {
    stage_ = shoots ? Stage::shooting : Stage::baking;
    if (!shoots) baking_ = std::make_unique<Baking>(w, settings_);
  }
}

void IrradianceCacheIntegrator::set_shot_photons(const world::World& w, std::vector<photons::Photon> global) {
  if (global.empty())
    throw InputError(w.desc.file, "/integrator/indirect/estimator",
                     "no photon reached a non-specular surface: final gathering has nothing to read");
  shot_ = global;
  const float radius = settings_.max_radius > 0.f ? settings_.max_radius : 0.05f * w.lights.scene_radius();
  const photons::PhotonTree tree(global.data(), global.size());  // the buffer moves with the vector
  fallback_ = std::make_unique<PhotonGatherEstimator>(w, tree, settings_.k, radius, settings_.cone, std::move(global));
}

std::optional<PreparationPass> IrradianceCacheIntegrator::next_pass() const {
  switch (stage_) {
    case Stage::shooting:
      return PreparationPass{"photons (final gathering)", shooting_->round_batches()};
    case Stage::baking:
      return PreparationPass{
          "irradiance cache pass " + std::to_string(baking_->pass() + 1) + "/" + std::to_string(baking_->passes()),
          uint32_t(baking_->candidates().size())};
    case Stage::tiles:
      break;
  }
  return std::nullopt;
}

std::vector<uint8_t> IrradianceCacheIntegrator::run_pass_task(const world::World& w, uint32_t task) const {
  if (stage_ == Stage::shooting) {
    photon::ShootSettings shoot;
    shoot.global_photons = settings_.global_photons;
    shoot.caustic_photons = 0;
    return photon::shoot_batch_bytes(w, shooting_->map(), uint32_t(shooting_->first_batch() + task), shoot);
  }
  NYTR_CHECK(stage_ == Stage::baking && task < baking_->candidates().size());
  return record_bytes(w, *fallback_, baking_->candidates()[task], settings_);
}

void IrradianceCacheIntegrator::finish_pass(const world::World& w, std::vector<std::vector<uint8_t>> results,
                                            int threads) {
  if (stage_ == Stage::shooting) {
    shooting_->add_round(results, threads);
    if (!shooting_->done()) return;
    const photon::ShootStats st = shooting_->stats;
    set_shot_photons(w, std::move(shooting_->global));
    shooting_.reset();
    log::info("irradiance cache: " + std::to_string(shot_.size()) + " photons shot for final gathering (" +
              std::to_string(st.emitted_global) + " paths)");
    if (cache_file_) {  // the records come from the file: no baking
      stage_ = Stage::tiles;
    } else {
      stage_ = Stage::baking;
      baking_ = std::make_unique<Baking>(w, settings_);
    }
    return;
  }
  NYTR_CHECK(stage_ == Stage::baking);
  baking_->add_records(results);
  if (!baking_->done()) return;
  const BakeStats st = baking_->stats;
  cache_ = IrradianceCache(baking_->cache.records(), 2.f * settings_.accuracy);
  baking_.reset();
  log::info("irradiance cache baked in the preparation pass: " + std::to_string(st.records) + " records in " +
            std::to_string(st.passes) + " passes");
  stage_ = Stage::tiles;
}

namespace {

constexpr char kStateMagic[4] = {'N', 'Y', 'I', 'C'};
constexpr uint32_t kStateVersion = 2;
static_assert(std::is_trivially_copyable_v<RecordCandidate>);

}  // namespace

std::vector<uint8_t> IrradianceCacheIntegrator::prepared_state() const {
  state::Writer out(kStateMagic, kStateVersion);
  out.put(uint32_t(stage_));
  if (stage_ == Stage::shooting) {
    out.put(uint32_t(shooting_->map()));
    out.put(shooting_->first_batch());
    out.put(shooting_->round_batches());
    return out.finish();
  }
  out.put_vector(shot_);
  if (stage_ == Stage::baking) {
    out.put(uint64_t(baking_->pass()));
    out.put_vector(baking_->candidates());
  } else {
    out.put_vector(cache_.records());
  }
  return out.finish();
}

void IrradianceCacheIntegrator::restore_prepared_state(const world::World& w, const uint8_t* data, size_t size) {
  state::Reader in(data, size, "irrcache prepared state", kStateMagic, kStateVersion);
  const uint32_t stage = in.get<uint32_t>("stage");
  if (stage > uint32_t(Stage::tiles)) in.fail("unknown stage " + std::to_string(stage));
  const bool shoots = settings_.estimator == "photons" && settings_.photons.empty();
  if (stage == uint32_t(Stage::shooting)) {
    if (!shoots) in.fail("a shooting stage for an estimator that shoots no photons");
    const uint32_t map = in.get<uint32_t>("map");
    const uint64_t first = in.get<uint64_t>("first batch");
    const uint32_t batches = in.get<uint32_t>("round batches");
    if (map != 0) in.fail("no photon map " + std::to_string(map) + " for final gathering");
    if (batches < 1 || batches > photon::Shooting::kMaxBatchesPerRound)
      in.fail("a round of " + std::to_string(batches) + " batches");
    shooting_->restore_round(int(map), first, batches);
    stage_ = Stage::shooting;
    in.expect_end();
    return;
  }
  std::vector<photons::Photon> shot = in.get_vector<photons::Photon>("photons");
  if (shot.empty() == shoots)
    in.fail(shoots ? "no photons for the final gathering" : "photons for an estimator that reads none");
  if (shoots) {
    shooting_.reset();
    set_shot_photons(w, std::move(shot));
  }
  if (stage == uint32_t(Stage::baking)) {
    const uint64_t pass = in.get<uint64_t>("pass");
    std::vector<RecordCandidate> candidates = in.get_vector<RecordCandidate>("candidates");
    if (!baking_) baking_ = std::make_unique<Baking>(w, settings_);
    baking_->restore_pass(size_t(std::min<uint64_t>(pass, SIZE_MAX)), std::move(candidates));
  } else {
    baking_.reset();
    cache_ = IrradianceCache(in.get_vector<Record>("records"), 2.f * settings_.accuracy);
  }
  stage_ = Stage(stage);
  in.expect_end();
}

IrradianceCacheIntegrator::IrradianceCacheIntegrator(const world::World& w, IrradianceCache cache, CacheSettings s)
    : settings_(std::move(s)), fallback_(make_estimator(w, settings_)), made_(true) {
  // Lookups at a and 2a (the fallback): the grid is built for 2a.
  cache_ = cache.max_accuracy() == 2.f * settings_.accuracy
               ? std::move(cache)
               : IrradianceCache(cache.records(), 2.f * settings_.accuracy);
}

namespace {

// Per channel a / b, 0 where b is 0, clamped to [0, 1] (the path tracer's diffuse share).
Color share(const Color& a, const Color& b) {
  Color r(0.f);
  for (int i = 0; i < 3; ++i) r[i] = b[i] > 0.f ? std::clamp(a[i] / b[i], 0.f, 1.f) : 0.f;
  return r;
}

}  // namespace

// Contributions are tagged as the path tracer tags them, by the scattering events before the light
// reached the camera: 0 emission seen directly, 1 direct, more indirect (a light sample at depth d
// is d + 1, the cache's light at depth d is d + 2: it scattered at least once before). With the
// light breakdown (film.effect_channels) each scattered contribution is split by the diffuse share
// of the primary hit at the direction it left that hit, as pt splits it (docs/RENDERING.md):
// * the primary hit's light sample by f_diffuse / f at the light's direction;
// * the cached irradiance by f_diffuse × E: all diffuse;
// * what the glossy and specular recursion brings back by the share of the lobes it sampled (mask
//   kNonDiffuse): those lobes have no diffuse term (every lobe with one, Lambert, Phong and
//   Lafortune, carries kDiffuse and is not followed), so it is all glossy / specular.
// `unshadowed` is the primary hit's light sample without its shadow test, `diffuse_albedo` its view
// response's diffuse reflectance.
namespace {

// One path of the integrator from `ray`: its contributions and primary-hit data into `rec` (with the
// breakdown into `fx` when given), `groups` per light group. `key` numbers the path's fallback
// gather ray (a pure function of the caller's sample).
void trace_sample(const world::World& w, const IrradianceCache& cache, const CacheSettings& settings,
                  const TerminalEstimator& fallback, intersect::Ray ray, float cone_width, float cone_spread,
                  sampling::Sampler& sampler, uint32_t key, film::SampleRecord& rec, film::EffectSample* fx,
                  std::vector<Color>& groups, uint64_t& rays, uint64_t& nonfinite) {
  constexpr int kSpecularDepth = 16;
  constexpr uint8_t kNonDiffuse = pbs::kReflection | pbs::kTransmission | pbs::kGlossy | pbs::kSpecular;
  const bool breakdown = fx != nullptr;
  Color L(0.f), emission(0.f), direct(0.f), indirect(0.f);
  // `diffuse`: the diffuse share of the contribution (breakdown only).
  auto add = [&](Color c, int light, int scatterings, const Color& diffuse) {
    if (!is_finite(c)) {
      ++nonfinite;
      return;
    }
    L += c;
    (scatterings == 0 ? emission : scatterings == 1 ? direct : indirect) += c;
    if (!groups.empty() && light >= 0) groups[w.lights[size_t(light)].group] += c;
    if (breakdown && scatterings > 0) {
      const Color d = c * diffuse, g = c - d;
      (scatterings == 1 ? fx->direct_diffuse : fx->indirect_diffuse) += d;
      (scatterings == 1 ? fx->direct_specular : fx->indirect_specular) += g;
    }
  };
  const Color kAllDiffuse(1.f), kNoDiffuse(0.f);
  Color beta(1.f);
  bool through_specular = true;  // emission seen so far only through delta lobes
  for (int depth = 0; depth < kSpecularDepth; ++depth) {
    intersect::Hit hit;
    ++rays;
    if (!w.intersector->intersect(ray, hit)) {
      if (through_specular)
        for (int li : w.lights.escaped_lights())
          add(beta * w.lights.escaped_Le(w.lights[size_t(li)], ray.d), li, depth, kNoDiffuse);
      break;
    }
    world::SurfaceInteraction si = w.interaction(ray, hit);
    const Vec3 wo = -ray.d;
    if (depth == 0) record_primary_hit(w, si, rec);
    const pbs::CompiledMaterial& mat = *si.material;
    const float footprint = cone_width + cone_spread * hit.t;
    pbs::ShadingPoint sp;
    pbs::CompiledMaterial::Registers regs;
    if (mat.reads_shading_point()) {
      sp = w.shading_point(si, ray, footprint);
      mat.eval_textures(sp, regs);
    }
    if (si.light >= 0 && through_specular)
      add(beta * mat.emission(regs, glm::dot(wo, si.Ng) > 0.f), si.light, depth, kNoDiffuse);
    pbs::BSDF bsdf(Frame(si.N), si.Ng);
    mat.build_bsdf(sp, regs, bsdf);
    if (depth == 0) {
      rec.albedo = bsdf.albedo();
      if (breakdown) fx->diffuse_albedo = bsdf.view_response().diffuse;
    }
    if (bsdf.lobe_count() == 0) break;
    if (bsdf.has_non_specular()) {
      // Direct light: one light sample (light sampling alone; emission reached through diffuse
      // and glossy lobes is counted here and nowhere else).
      const Vec2 ul = sampler.get_2d();
      if (w.lights.size() > 0) {
        const DirectSample ds = sample_direct(w, si, bsdf, wo, ul, rays, 1.f, false);
        if (breakdown && depth == 0) fx->unshadowed += ds.unshadowed;
        if (ds.valid)
          add(beta * ds.L, ds.light, depth + 1,
              breakdown && depth == 0 ? share(bsdf.f_diffuse(wo, ds.wi), bsdf.f(wo, ds.wi)) : kNoDiffuse);
      }
      // Diffuse indirect light from the cache.
      if (bsdf.flags() & pbs::kDiffuse) {
        Vec3 n = bsdf.frame().n;
        if (glm::dot(n, wo) < 0.f) n = -n;
        const Color fd = bsdf.f_diffuse(wo, n);
        Color E(0.f);
        if (!cache.interpolate(si.P, n, settings.accuracy, settings.gradients, &E) &&
            !cache.interpolate(si.P, n, 2.f * settings.accuracy, settings.gradients, &E)) {
          // No record applies (a point the placement passes did not see): one gather ray.
          const Vec2 ug = sampler.get_2d();
          const Vec3 d = Frame(n).to_world(sampling::square_to_cosine_hemisphere(ug));
          float dist;
          E = kPi * fallback.incident(w, w.spawn(si.P, si.Ng, d), key, &dist, rays);
        }
        add(beta * fd * E, -1, depth + 2, depth == 0 ? kAllDiffuse : kNoDiffuse);
      }
    } else {
      (void)sampler.get_2d();
    }
    // Glossy and specular lobes by recursion.
    if (!(bsdf.flags() & (pbs::kGlossy | pbs::kSpecular))) break;
    const float uc = sampler.get_1d();
    const Vec2 u = sampler.get_2d();
    auto bs = bsdf.sample(wo, uc, u, pbs::TransportMode::radiance, kNonDiffuse);
    if (!bs || is_black(bs->weight)) break;
    beta *= bs->weight;
    through_specular = through_specular && bs->is_specular();
    cone_width = footprint;
    if (!bs->is_specular()) cone_spread = std::max(cone_spread, 0.1f);
    ray = w.spawn(si.P, si.Ng, bs->wi);
    if (max_component(beta) < 1e-4f) break;
  }
  rec.L = L;
  rec.emission = emission;
  rec.direct = direct;
  rec.indirect = indirect;
}

// The integrator's radiance queries (path C live's light queries at surfaces seen in mirrors and
// glass): the paths of its camera samples from the query's ray, with the integrator's cache.
class CacheQuery : public RadianceQuery {
 public:
  CacheQuery(const world::World& w, const IrradianceCache& cache, const CacheSettings& settings,
             const TerminalEstimator& fallback)
      : w_(w), cache_(cache), settings_(settings), fallback_(fallback) {}
  RadianceEstimate radiance(const Vec3& x, const Vec3& omega, float cone_width, float cone_spread, uint32_t query,
                            uint32_t samples) const override {
    intersect::Ray ray;
    ray.o = x;
    ray.d = omega;
    return estimate(ray, cone_width, cone_spread, query, samples, -1);
  }
  RadianceEstimate irradiance(const Vec3& x, const Vec3& n, uint32_t query, uint32_t samples) const override {
    // E = π E_cos[L] over cosine-weighted directions (dimensions 0-1 of row -2), as pt's query.
    RadianceEstimate out;
    out.groups.assign(w_.light_group_names.size(), Color(0.f));
    if (samples == 0) return out;
    sampling::Sampler sampler(w_.desc.seed, samples);
    const Frame frame(n);
    for (uint32_t s = 0; s < samples; ++s) {
      sampler.start(IVec2(int(query & 0x7fffffffu), -2), s);
      const Vec3 d = frame.to_world(sampling::square_to_cosine_hemisphere(sampler.get_2d()));
      RadianceEstimate e = estimate(w_.spawn(x, n, d), 0.f, 0.1f, uint32_t(sampling::hash(query, s)), 1, -4);
      out.hit = out.hit || e.hit;
      for (auto [a, b] : {std::pair{&out.L, &e.L},
                          {&out.emission, &e.emission},
                          {&out.direct, &e.direct},
                          {&out.indirect, &e.indirect}})
        *a += *b;
      for (size_t g = 0; g < out.groups.size(); ++g) out.groups[g] += e.groups[g];
      out.rays += e.rays;
    }
    const float k = kPi / float(samples);
    for (Color* c : {&out.L, &out.emission, &out.direct, &out.indirect}) *c *= k;
    for (Color& g : out.groups) g *= k;
    return out;
  }

 private:
  // `row`: the sampler's row of the query's "pixels" (below every camera pixel).
  RadianceEstimate estimate(const intersect::Ray& ray, float cone_width, float cone_spread, uint32_t query,
                            uint32_t samples, int row) const {
    RadianceEstimate out;
    out.groups.assign(w_.light_group_names.size(), Color(0.f));
    if (samples == 0) return out;
    sampling::Sampler sampler(w_.desc.seed, samples);
    std::vector<Color> groups(out.groups.size());
    uint64_t nonfinite = 0;
    for (uint32_t s = 0; s < samples; ++s) {
      sampler.start(IVec2(int(query & 0x7fffffffu), row), s);
      sampler.skip(2);  // a camera sample's film position: the path's dimensions are a camera path's
      std::fill(groups.begin(), groups.end(), Color(0.f));
      film::SampleRecord rec;
      film::EffectSample fx;
      const uint32_t key =
          uint32_t(sampling::hash(uint64_t(query), uint64_t(uint32_t(row)), uint64_t(s), 1u) & 0x7fffffffu);
      trace_sample(w_, cache_, settings_, fallback_, ray, cone_width, cone_spread, sampler, key, rec, &fx, groups,
                   out.rays, nonfinite);
      out.hit = out.hit || rec.hit;
      out.add_sample(rec.L, rec.emission, rec.direct, rec.indirect, fx, groups);
    }
    out.divide(samples);
    return out;
  }
  const world::World& w_;
  const IrradianceCache& cache_;
  const CacheSettings& settings_;
  const TerminalEstimator& fallback_;
};

}  // namespace

// Contributions are tagged as the path tracer tags them, by the scattering events before the light
// reached the camera: 0 emission seen directly, 1 direct, more indirect (a light sample at depth d
// is d + 1, the cache's light at depth d is d + 2: it scattered at least once before). With the
// light breakdown (film.effect_channels) each scattered contribution is split by the diffuse share
// of the primary hit at the direction it left that hit, as pt splits it (docs/RENDERING.md):
// * the primary hit's light sample by f_diffuse / f at the light's direction;
// * the cached irradiance by f_diffuse × E: all diffuse;
// * what the glossy and specular recursion brings back by the share of the lobes it sampled (mask
//   kNonDiffuse): those lobes have no diffuse term (every lobe with one, Lambert, Phong and
//   Lafortune, carries kDiffuse and is not followed), so it is all glossy / specular.
// `unshadowed` is the primary hit's light sample without its shadow test, `diffuse_albedo` its view
// response's diffuse reflectance.
void IrradianceCacheIntegrator::render_tile(const world::World& w, const Tile& tile, TileOutput& out) const {
  film::Film& film = out.film;
  TileStats& stats = out.stats;
  sampling::Sampler sampler(w.desc.seed, uint32_t(w.desc.film.spp));
  std::vector<Color> groups(w.light_group_names.size());
  const bool breakdown = film.layout().effect_channels;
  uint64_t rays = 0, nonfinite = 0;
  for (int y = tile.y0; y < tile.y1; ++y)
    for (int x = tile.x0; x < tile.x1; ++x)
      for (uint32_t s = tile.sample_begin; s < tile.sample_end; ++s) {
        sampler.start(IVec2(x, y), s);
        intersect::Ray ray = w.camera.generate(Vec2(float(x), float(y)) + sampler.get_pixel_2d());
        std::fill(groups.begin(), groups.end(), Color(0.f));
        film::SampleRecord rec;
        film::EffectSample fx;
        if (breakdown) rec.fx = &fx;
        const uint32_t key = uint32_t(sampling::hash(uint64_t(x), uint64_t(y), uint64_t(s), 1u) & 0x7fffffffu);
        trace_sample(w, cache_, settings_, *fallback_, ray, w.camera.cone_width(), w.camera.cone_spread(), sampler, key,
                     rec, breakdown ? &fx : nullptr, groups, rays, nonfinite);
        rec.light_groups = groups.empty() ? nullptr : groups.data();
        film.add_sample(x, y, rec);
        ++stats.camera_samples;
      }
  stats.rays += rays;
  stats.nonfinite += nonfinite;
}

std::unique_ptr<RadianceQuery> IrradianceCacheIntegrator::radiance_query(const world::World& w) const {
  if (!fallback_) return nullptr;  // not attached: no cache yet
  return std::make_unique<CacheQuery>(w, cache_, settings_, *fallback_);
}

}  // namespace nytr::integrators::irrcache
