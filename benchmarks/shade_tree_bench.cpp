// The cost of the compiled shade tree in the path loop, against a hand-written Lambert.
//
//   build/bin/shade_tree_bench [SPP] [ROUNDS]
//
// The bundled Cornell box (all Lambert, with an emitter) is path traced twice per round by the
// same loop — camera ray, intersection, emission, next-event estimation with MIS, BSDF sampling,
// Russian roulette after 3 bounces — once building each BSDF through the material's compiled tree
// (shading point, texture program, build_bsdf) and once adding a LambertLobe of the material's
// colour by hand. Rounds alternate the two so machine noise hits both alike; each is timed by the
// thread's CPU clock. It prints the median ns per camera sample of each and their ratio; target:
// tree / hand <= 1.05 (issue: a tree of one lambert costs at most 5% more per sample).
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "integrators/direct.h"
#include "mesh_lib.h"
#include "sampling/sampler.h"
#include "scene/scene.h"
#include "world/world.h"

using namespace nytr;

namespace {

double cpu_seconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

struct HandLambert {
  std::vector<Color> albedo, emission;  // per material
};

// One pass over the image; `hand` null: through the compiled tree. Returns the sum of radiance
// (so that nothing is optimised away, and both variants can be checked to agree).
template <bool kTree>
double render(const world::World& w, const HandLambert& hand, int spp) {
  sampling::Sampler sampler(w.desc.seed, uint32_t(spp));
  double sum = 0;
  uint64_t rays = 0;
  for (int y = 0; y < w.camera.height; ++y)
    for (int x = 0; x < w.camera.width; ++x)
      for (int s = 0; s < spp; ++s) {
        sampler.start(IVec2(x, y), uint32_t(s));
        intersect::Ray ray = w.camera.generate(Vec2(float(x), float(y)) + sampler.get_pixel_2d());
        Color beta(1.f), L(0.f);
        bool specular = false;
        float prev_pdf = 0.f;
        float cone_width = w.camera.cone_width(), cone_spread = w.camera.cone_spread();
        for (int depth = 0; depth < 64; ++depth) {
          intersect::Hit hit;
          if (!w.intersector->intersect(ray, hit)) break;
          world::SurfaceInteraction si = w.interaction(ray, hit);
          const Vec3 wo = -ray.d;
          pbs::BSDF bsdf(Frame(si.N), si.Ng);
          Color Le(0.f);
          if constexpr (kTree) {
            const pbs::CompiledMaterial& mat = *si.material;
            pbs::ShadingPoint sp;
            pbs::CompiledMaterial::Registers regs;
            if (mat.reads_shading_point()) {  // as the path tracer does
              sp = w.shading_point(si, ray, cone_width + cone_spread * hit.t);
              mat.eval_textures(sp, regs);
            }
            if (si.light >= 0) Le = mat.emission(regs, glm::dot(wo, si.Ng) > 0.f);
            mat.build_bsdf(sp, regs, bsdf);
          } else {
            if (si.light >= 0 && glm::dot(wo, si.Ng) > 0.f) Le = hand.emission[si.material_id];
            pbs::Lobe lobe;
            lobe.type = pbs::LobeType::lambert;
            lobe.lambert = {hand.albedo[si.material_id]};
            bsdf.add(lobe, Color(1.f));
          }
          if (!is_black(Le)) {
            float weight = 1.f;
            if (depth > 0 && !specular) {
              float lp =
                  w.lights.choice_pmf(si.light) * w.lights.pdf_Li(w.lights[size_t(si.light)], ray.o, ray.d, hit.t);
              weight = integrators::power_heuristic(prev_pdf, lp);
            }
            L += beta * Le * weight;
          }
          float ul = sampler.get_1d();
          Vec2 u2 = sampler.get_2d();
          integrators::DirectSample ds = integrators::sample_direct(w, si, bsdf, wo, ul, u2, rays);
          if (ds.valid) L += beta * ds.L;
          float uc = sampler.get_1d();
          auto bs = bsdf.sample(wo, uc, sampler.get_2d());
          if (!bs || is_black(bs->weight)) break;
          beta *= bs->weight;
          specular = bs->is_specular();
          prev_pdf = bs->pdf;
          cone_width += cone_spread * hit.t;
          ray = w.spawn(si.P, si.Ng, bs->wi);
          if (depth >= 3) {
            float q = std::max(0.f, 1.f - max_component(beta));
            if (sampler.get_1d() < q) break;
            beta /= 1.f - q;
          }
        }
        sum += double(L.r + L.g + L.b);
      }
  return sum;
}

}  // namespace

int main(int argc, char** argv) {
  const int spp = argc > 1 ? std::max(1, std::atoi(argv[1])) : 16;
  const int rounds = argc > 2 ? std::max(1, std::atoi(argv[2])) : 7;
  namespace fs = std::filesystem;
  const fs::path root = NYTR_SOURCE_DIR;
  const fs::path dir = fs::temp_directory_path() / "nytr-shade-tree-bench";
  fs::create_directories(dir);
  mesh::build_geometry((root / "pipelines/scenes/cornell-box/cornell-box.obj").string(), (dir / "cornell.nyg").string(),
                       {});
  nlohmann::json doc = {
      {"camera", {{"position", {278, 273, -800}}, {"look_at", {278, 273, 0}}, {"up", {0, 1, 0}}, {"fov", 39.3077}}},
      {"film", {{"width", 128}, {"height", 128}, {"spp", spp}}},
      {"objects", {{{"geometry", "cornell.nyg"}}}}};
  auto world = world::build_world(scene::parse_scene(doc, "bench", dir.string()));
  const world::World& w = *world;
  HandLambert hand;
  for (const pbs::CompiledMaterial& m : w.materials) {
    Color albedo(0.f);
    for (const pbs::ClosureTerm& t : m.terms)
      if (t.kind == pbs::ClosureTerm::Kind::lambert)
        albedo = t.color.value;
      else if (t.kind != pbs::ClosureTerm::Kind::emission) {
        std::fprintf(stderr, "shade_tree_bench: material %s is not a lambert\n", m.name.c_str());
        return 1;
      }
    hand.albedo.push_back(albedo);
    hand.emission.push_back(m.emission(pbs::ShadingPoint{}, true));
  }
  std::vector<double> tree_ns, hand_ns;
  double tree_sum = 0, hand_sum = 0;
  const double samples = double(w.camera.width) * w.camera.height * spp;
  for (int r = 0; r < rounds; ++r) {
    double t0 = cpu_seconds();
    tree_sum = render<true>(w, hand, spp);
    double t1 = cpu_seconds();
    hand_sum = render<false>(w, hand, spp);
    double t2 = cpu_seconds();
    tree_ns.push_back((t1 - t0) / samples * 1e9);
    hand_ns.push_back((t2 - t1) / samples * 1e9);
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  std::vector<double> ratios;
  for (int r = 0; r < rounds; ++r) ratios.push_back(tree_ns[size_t(r)] / hand_ns[size_t(r)]);
  std::printf("cornell 128x128, %d spp, %d rounds (thread CPU time)\n", spp, rounds);
  std::printf("compiled tree : %8.1f ns/sample (median)\n", median(tree_ns));
  std::printf("hand lambert  : %8.1f ns/sample (median)\n", median(hand_ns));
  std::printf("ratio tree/hand: %.3f (median of per-round ratios; target <= 1.05)\n", median(ratios));
  std::printf("same image: radiance sums %.6e vs %.6e\n", tree_sum, hand_sum);
  return tree_sum == hand_sum ? 0 : 1;
}
