// world/camera.cpp — camera rays, and the camera's importance: the adjoint of generate() (world.h)
// for light tracing and bidirectional path tracing (Veach 1997 §8.1.1; pbrt-v3 §16.1.1 for the pinhole).
#include "world/world.h"

namespace nytr::world {

Camera::Camera(const scene::CameraDesc& d, int w, int h) : position(d.position), width(w), height(h) {
  forward = glm::normalize(d.look_at - d.position);
  right = glm::normalize(glm::cross(forward, d.up));
  up = glm::cross(right, forward);
  tan_half_fov = std::tan(glm::radians(d.fov) * 0.5f);
  aspect = float(w) / float(h);
  orthographic = d.type == "orthographic";
  half_height = 0.5f * d.ortho_height;
}

intersect::Ray Camera::generate(Vec2 film) const {
  float nx = 2.f * film.x / float(width) - 1.f, ny = 1.f - 2.f * film.y / float(height);
  intersect::Ray r;
  if (orthographic) {
    r.o = position + right * (nx * half_height * aspect) + up * (ny * half_height);
    r.d = forward;
    return r;
  }
  float sx = nx * tan_half_fov * aspect;
  float sy = ny * tan_half_fov;
  r.o = position;
  r.d = glm::normalize(forward + sx * right + sy * up);
  return r;
}

float Camera::film_area() const {
  if (orthographic) return 4.f * half_height * half_height * aspect;
  return 4.f * tan_half_fov * tan_half_fov * aspect;
}

bool Camera::raster_of(const intersect::Ray& ray, Vec2* film) const {
  float nx, ny;
  if (orthographic) {
    if (!(glm::dot(ray.d, forward) > 1.f - 1e-5f)) return false;
    Vec3 o = ray.o - position;
    if (std::abs(glm::dot(o, forward)) > 1e-4f * (1.f + half_height)) return false;  // not on the view plane
    nx = glm::dot(o, right) / (half_height * aspect);
    ny = glm::dot(o, up) / half_height;
  } else {
    float c = glm::dot(ray.d, forward);
    if (!(c > 0.f)) return false;
    nx = glm::dot(ray.d, right) / (c * tan_half_fov * aspect);
    ny = glm::dot(ray.d, up) / (c * tan_half_fov);
  }
  // The inverse of generate()'s nx = 2 x / W - 1, ny = 1 - 2 y / H.
  Vec2 f(0.5f * (nx + 1.f) * float(width), 0.5f * (1.f - ny) * float(height));
  if (!(f.x >= 0.f && f.x < float(width) && f.y >= 0.f && f.y < float(height))) return false;
  if (film) *film = f;
  return true;
}

float Camera::We(const intersect::Ray& ray, Vec2* film) const {
  if (!raster_of(ray, film)) return 0.f;
  if (orthographic) return 1.f / film_area();
  float c = glm::dot(ray.d, forward);
  float c2 = c * c;
  return 1.f / (film_area() * c2 * c2);
}

void Camera::pdf_We(const intersect::Ray& ray, float* pdf_pos, float* pdf_dir) const {
  *pdf_pos = 0.f;
  *pdf_dir = 0.f;
  if (!raster_of(ray, nullptr)) return;
  if (orthographic) {
    *pdf_pos = 1.f / film_area();
    *pdf_dir = 1.f;
    return;
  }
  float c = glm::dot(ray.d, forward);
  *pdf_pos = 1.f;
  *pdf_dir = 1.f / (film_area() * c * c * c);
}

std::optional<Camera::ImportanceSample> Camera::sample_Wi(const Vec3& p) const {
  ImportanceSample s;
  intersect::Ray ray;
  if (orthographic) {
    float depth = glm::dot(p - position, forward);
    if (!(depth > 0.f)) return std::nullopt;
    s.p_lens = p - forward * depth;
    s.wi = -forward;
    s.dist = depth;
    s.pdf = 1.f;
    ray.o = s.p_lens;
    ray.d = forward;
  } else {
    Vec3 d = position - p;
    float d2 = glm::dot(d, d);
    if (!(d2 > 0.f)) return std::nullopt;
    s.dist = std::sqrt(d2);
    s.wi = d / s.dist;
    s.p_lens = position;
    ray.o = position;
    ray.d = -s.wi;
    float c = glm::dot(ray.d, forward);
    if (!(c > 0.f)) return std::nullopt;
    s.pdf = d2 / c;
  }
  s.Wi = We(ray, &s.film);
  if (!(s.Wi > 0.f)) return std::nullopt;
  return s;
}

}  // namespace nytr::world
