#define GL_GLEXT_PROTOTYPES 1
#include "wayfind/sim/renderer.h"

#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace wayfind::sim {
namespace {

constexpr float kNear = 0.05f;
constexpr float kFar = 200.0f;

const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_pos_W;
layout(location = 1) in vec3 a_normal_W;
layout(location = 2) in vec3 a_color;
layout(location = 3) in vec2 a_tex;       // texture kind, scale (m)
layout(location = 4) in uint a_label;     // class | instance << 8
layout(location = 5) in float a_gloss;
uniform mat3 u_R_CW;
uniform vec3 u_t_CW;
uniform vec4 u_proj;                      // 2fx/W, 2(cx+.5)/W-1, 2fy/H, 2(cy+.5)/H-1
uniform vec2 u_zmap;                      // (f+n)/(f-n), -2fn/(f-n)
out vec3 v_pos_C;
out vec3 v_pos_W;
flat out vec3 v_normal_C;
flat out vec3 v_color;
flat out vec2 v_tex;
flat out uint v_label;
flat out float v_gloss;
void main() {
  vec3 p = u_R_CW * a_pos_W + u_t_CW;     // optical frame: z forward, y down
  v_pos_C = p;
  v_pos_W = a_pos_W;
  v_normal_C = u_R_CW * a_normal_W;
  v_color = a_color;
  v_tex = a_tex;
  v_label = a_label;
  v_gloss = a_gloss;
  // Image rows map to GL rows directly (row 0 = top), so no flip is needed on read-back.
  gl_Position = vec4(u_proj.x * p.x + u_proj.y * p.z, u_proj.z * p.y + u_proj.w * p.z,
                     u_zmap.x * p.z + u_zmap.y, p.z);
}
)";

// Variants are compiled with WITH_COLOR / WITH_NORMALS / WITH_LIGHTS defined: colour shading is the
// costly part on llvmpipe, so frames that do not need it skip it.
const char* kFragmentShader = R"(
in vec3 v_pos_C;
in vec3 v_pos_W;
flat in vec3 v_normal_C;
flat in vec3 v_color;
flat in vec2 v_tex;
flat in uint v_label;
flat in float v_gloss;
uniform vec3 u_up_C;
// Ceiling lights: position in C, intensity, the world-to-light transform and the light's square
// depth map (z in the light's frame, 0 = nothing) for shadows.
uniform int u_nlights;
uniform vec3 u_light_C[2];
uniform float u_light_int[2];
uniform mat3 u_L_R[2];
uniform vec3 u_L_t[2];
uniform vec3 u_L_proj;  // f, c (pixels), size
uniform sampler2D u_shadow0;
uniform sampler2D u_shadow1;
float Lit(int i, vec3 pW) {
  vec3 p = u_L_R[i] * pW + u_L_t[i];
  if (p.z <= 0.05) return 1.0;
  vec2 uv = (u_L_proj.x * p.xy / p.z + u_L_proj.y + 0.5) / u_L_proj.z;
  if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0)))) return 1.0;
  float zs = i == 0 ? texture(u_shadow0, uv).r : texture(u_shadow1, uv).r;
  return (zs > 0.0 && p.z > zs + 0.03 + 0.01 * p.z) ? 0.0 : 1.0;
}
layout(location = 0) out vec4 o_color;
layout(location = 1) out float o_depth;
layout(location = 2) out uint o_label;
layout(location = 3) out vec4 o_normal;
float hash(vec3 c) { return fract(sin(dot(c, vec3(12.9898, 78.233, 37.719))) * 43758.5453); }
float vnoise(vec3 p) {
  vec3 i = floor(p); vec3 f = fract(p); f = f * f * (3.0 - 2.0 * f);
  float a = mix(mix(hash(i), hash(i + vec3(1,0,0)), f.x), mix(hash(i + vec3(0,1,0)), hash(i + vec3(1,1,0)), f.x), f.y);
  float b = mix(mix(hash(i + vec3(0,0,1)), hash(i + vec3(1,0,1)), f.x), mix(hash(i + vec3(0,1,1)), hash(i + vec3(1,1,1)), f.x), f.y);
  return mix(a, b, f.z);
}
void main() {
  vec3 n = normalize(v_normal_C);
  if (dot(n, v_pos_C) > 0.0) n = -n;
  o_depth = v_pos_C.z;
  o_label = (v_label & 0xffffffu) | (uint(abs(dot(n, normalize(-v_pos_C))) * 255.0 + 0.5) << 24);
#ifdef WITH_NORMALS
  o_normal = vec4(n * 0.5 + 0.5, 1.0);
#endif
#ifdef WITH_COLOR
  int kind = int(v_tex.x + 0.5);
  float s = v_tex.y;
  vec3 p = v_pos_W;
  float k = 1.0;
  if (kind == 1) {
    k = mod(floor(p.x / s) + floor(p.y / s) + floor(p.z / s), 2.0) < 0.5 ? 0.72 : 1.0;
  } else if (kind == 2) {
    k = 0.82 + 0.36 * hash(floor(p / (0.02 * s)));
  } else if (kind == 3) {
    k = 0.7 + 0.35 * vnoise(p / (0.15 * s)) + 0.15 * hash(floor(p / 0.004));
  } else if (kind == 4) {
    k = fract((p.x + p.y + p.z) / s) < 0.5 ? 0.8 : 1.0;
  }
#ifdef WITH_LIGHTS
  {
    // Diffuse with distance falloff and shadows, plus a specular reflection of each light on
    // glossy surfaces (Blinn-Phong).
    vec3 V = normalize(-v_pos_C);
    float diff = 0.0, spec = 0.0;
    for (int i = 0; i < 2; ++i) {
      if (i >= u_nlights) break;
      vec3 Lv = u_light_C[i] - v_pos_C;
      float d2 = dot(Lv, Lv);
      vec3 L = Lv * inversesqrt(d2);
      float lit = Lit(i, v_pos_W) * u_light_int[i] / (1.0 + 0.08 * d2);
      diff += lit * max(dot(n, L), 0.0);
      spec += lit * pow(max(dot(n, normalize(L + V)), 0.0), 60.0);
    }
    o_color = vec4(clamp(v_color * k * (0.3 + 1.1 * diff) + vec3(v_gloss * 1.5 * spec), 0.0, 1.0),
                   1.0);
  }
#else
  float head = abs(dot(n, normalize(-v_pos_C)));
  float over = max(dot(n, u_up_C), 0.0);
  o_color = vec4(clamp(v_color * k * (0.25 + 0.5 * head + 0.3 * over), 0.0, 1.0), 1.0);
#endif
#endif
}
)";

const char* kDepthFragmentShader = R"(#version 330 core
in vec3 v_pos_C;
layout(location = 1) out float o_depth;
void main() { o_depth = v_pos_C.z; }
)";

GLuint Compile(GLenum type, const char* src) {
  GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("shader compile failed: ") + log);
  }
  return s;
}

GLuint Link(const char* vs, const std::string& fs) {
  GLuint p = glCreateProgram();
  GLuint v = Compile(GL_VERTEX_SHADER, vs), f = Compile(GL_FRAGMENT_SHADER, fs.c_str());
  glAttachShader(p, v);
  glAttachShader(p, f);
  glLinkProgram(p);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetProgramInfoLog(p, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("shader link failed: ") + log);
  }
  return p;
}

struct Vertex {
  float pos[3];
  float normal[3];
  float color[3];
  float tex[2];
  uint32_t label;
  float gloss;
};

// The light's depth map: square, looking straight down, 70 deg either side.
constexpr int kLightMapPx = 1024;
constexpr double kLightHalfFovDeg = 70.0;

}  // namespace

namespace {
// Where each pixel of a distorted image takes its sample in a pinhole canvas with the same
// focal lengths that holds every pixel's ray.
struct DistortionMap {
  sensors::Intrinsics k;       // the distorted camera the map is for
  sensors::Intrinsics canvas;  // the pinhole drawn
  std::vector<int32_t> src;    // per pixel of k: index into the canvas (-1: none)

  bool For(const sensors::Intrinsics& a) const { return !src.empty() && a == k; }
  void Build(const sensors::Intrinsics& d) {
    const int W = d.width, H = d.height;
    std::vector<Eigen::Vector2d> at(static_cast<size_t>(W) * H);
    double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300;
    for (int v = 0; v < H; ++v) {
      for (int u = 0; u < W; ++u) {
        const Eigen::Vector2d r = d.PixelRay(u, v);
        const Eigen::Vector2d p(d.fx * r.x() + d.cx, d.fy * r.y() + d.cy);
        at[static_cast<size_t>(v) * W + u] = p;
        u0 = std::min(u0, p.x());
        u1 = std::max(u1, p.x());
        v0 = std::min(v0, p.y());
        v1 = std::max(v1, p.y());
      }
    }
    const double ou = std::floor(u0) - 1, ov = std::floor(v0) - 1;
    const double cw = std::ceil(u1) - ou + 2, ch = std::ceil(v1) - ov + 2;
    if (cw > 4.0 * W || ch > 4.0 * H) {
      throw std::invalid_argument(
          "lens distortion too strong to render: its rays need a pinhole image of " +
          std::to_string(static_cast<long>(cw)) + "x" + std::to_string(static_cast<long>(ch)));
    }
    canvas = sensors::Intrinsics{
        static_cast<int>(cw), static_cast<int>(ch), d.fx, d.fy, d.cx - ou, d.cy - ov};
    src.resize(at.size());
    for (size_t i = 0; i < at.size(); ++i) {
      const long cu = std::lround(at[i].x() - ou), cv = std::lround(at[i].y() - ov);
      src[i] = cu >= 0 && cu < canvas.width && cv >= 0 && cv < canvas.height
                   ? static_cast<int32_t>(cv * canvas.width + cu)
                   : -1;
    }
    k = d;
  }
};

// out[i] = in[src[i] * n .. + n) for each pixel (zero where src is -1); empty stays empty.
template <typename T>
void Remap(const std::vector<T>& in, const std::vector<int32_t>& src, size_t n,
           std::vector<T>& out) {
  if (in.empty()) {
    out.clear();
    return;
  }
  out.resize(src.size() * n);
  for (size_t i = 0; i < src.size(); ++i) {
    for (size_t c = 0; c < n; ++c) {
      out[i * n + c] = src[i] < 0 ? T{} : in[static_cast<size_t>(src[i]) * n + c];
    }
  }
}
}  // namespace

struct Renderer::Impl {
  DistortionMap distortion;
  RenderedView canvas_view;  // the pinhole view a distorted one is taken from
  OSMesaContext ctx = nullptr;
  std::vector<uint8_t> dummy;  // default framebuffer (unused; rendering goes to the FBO)
  GLuint program[2][2] = {{0, 0}, {0, 0}};  // [color][normals]
  GLuint lit_program[2] = {0, 0};           // [normals]: colour lit by the scene's lights
  GLuint depth_program = 0;
  GLuint vao = 0, vbo = 0;
  GLsizei vertex_count = 0;
  // What moves (people): drawn after the static scene, and into the lights' shadow maps
  // again before the next lit colour image once it has moved.
  GLuint moving_vao = 0, moving_vbo = 0;
  GLsizei moving_count = 0;
  bool light_maps_stale = false;
  std::vector<Vertex> moving_verts;
  // Offscreen targets: [0] for full views, [1] for depth-only views (the projector, often at
  // another size), so alternating between them never reallocates.
  struct Target {
    GLuint fbo = 0, rb_depth = 0;
    GLuint tex[4] = {0, 0, 0, 0};
    int w = 0, h = 0;
  };
  Target targets[2];
  Target* cur = &targets[0];
  Target light_maps[scenes::kMaxLights];
  std::vector<scenes::Light> lights;

  static sensors::Intrinsics LightIntrinsics() {
    sensors::Intrinsics k;
    k.width = k.height = kLightMapPx;
    k.fx = k.fy = 0.5 * kLightMapPx / std::tan(kLightHalfFovDeg * M_PI / 180);
    k.cx = k.cy = 0.5 * kLightMapPx - 0.5;
    return k;
  }
  // Light frame L: optical, z straight down (world -z), x along world x.
  static Eigen::Isometry3d LightPose(const scenes::Light& l) {
    Eigen::Isometry3d X_WL = Eigen::Isometry3d::Identity();
    X_WL.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
    X_WL.translation() = l.position_W.cast<double>();
    return X_WL;
  }

  // Depth maps from each light, once per upload (the scene and its lights are static).
  void RenderLightMaps() {
    const sensors::Intrinsics k = LightIntrinsics();
    const GLenum bufs[4] = {GL_NONE, GL_COLOR_ATTACHMENT1, GL_NONE, GL_NONE};
    for (size_t i = 0; i < lights.size(); ++i) {
      EnsureFbo(light_maps[i], k.width, k.height);
      glBindFramebuffer(GL_FRAMEBUFFER, light_maps[i].fbo);
      glViewport(0, 0, k.width, k.height);
      glDrawBuffers(4, bufs);
      glEnable(GL_DEPTH_TEST);
      glDepthFunc(GL_LESS);
      const float zero[4] = {0, 0, 0, 0};
      const float one = 1.0f;
      glClearBufferfv(GL_DEPTH, 0, &one);
      glClearBufferfv(GL_COLOR, 1, zero);
      SetCamera(depth_program, LightPose(lights[i]), k);
      glBindVertexArray(vao);
      glDrawArrays(GL_TRIANGLES, 0, vertex_count);
      if (moving_count > 0) {
        glBindVertexArray(moving_vao);
        glDrawArrays(GL_TRIANGLES, 0, moving_count);
      }
    }
    glFinish();
    light_maps_stale = false;
  }

  void SetLights(GLuint prog, const Eigen::Isometry3d& X_WC) {
    const GLint nl = glGetUniformLocation(prog, "u_nlights");
    if (nl < 0) return;
    glUniform1i(nl, static_cast<GLint>(lights.size()));
    if (lights.empty()) return;
    const Eigen::Isometry3d X_CW = X_WC.inverse();
    const sensors::Intrinsics k = LightIntrinsics();
    glUniform3f(glGetUniformLocation(prog, "u_L_proj"), static_cast<float>(k.fx),
                static_cast<float>(k.cx), static_cast<float>(k.width));
    // Names built with snprintf: GCC 12 at -O3 warns falsely (-Wrestrict) on string concatenation.
    char name[64];
    auto loc = [&](const char* base, size_t i) {
      std::snprintf(name, sizeof name, "%s[%zu]", base, i);
      return glGetUniformLocation(prog, name);
    };
    for (size_t i = 0; i < lights.size(); ++i) {
      const Eigen::Vector3f p_C = (X_CW * lights[i].position_W.cast<double>()).cast<float>();
      const Eigen::Isometry3d X_LW = LightPose(lights[i]).inverse();
      const Eigen::Matrix3f R = X_LW.rotation().cast<float>();
      const Eigen::Vector3f t = X_LW.translation().cast<float>();
      glUniform3fv(loc("u_light_C", i), 1, p_C.data());
      glUniform1f(loc("u_light_int", i), lights[i].intensity);
      glUniformMatrix3fv(loc("u_L_R", i), 1, GL_FALSE, R.data());
      glUniform3fv(loc("u_L_t", i), 1, t.data());
      glActiveTexture(GL_TEXTURE0 + static_cast<GLenum>(i));
      glBindTexture(GL_TEXTURE_2D, light_maps[i].tex[1]);
      std::snprintf(name, sizeof name, "u_shadow%zu", i);
      glUniform1i(glGetUniformLocation(prog, name), static_cast<GLint>(i));
    }
    glActiveTexture(GL_TEXTURE0);
  }
  std::vector<uint32_t> label_buf;
  std::vector<uint8_t> normal_buf;
  std::vector<uint8_t> rgba_buf;

  void MakeCurrent() {
    if (!OSMesaMakeCurrent(ctx, dummy.data(), GL_UNSIGNED_BYTE, 4, 4)) {
      throw std::runtime_error("OSMesaMakeCurrent failed");
    }
  }

  static void Free(Target& t) {
    if (!t.fbo) return;
    glDeleteFramebuffers(1, &t.fbo);
    glDeleteTextures(4, t.tex);
    glDeleteRenderbuffers(1, &t.rb_depth);
    t = Target{};
  }

  void EnsureFbo(Target& t, int w, int h) {
    if (w == t.w && h == t.h) return;
    Free(t);
    glGenFramebuffers(1, &t.fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, t.fbo);
    GLuint* tex = t.tex;
    glGenTextures(4, tex);
    const GLenum internal[4] = {GL_RGBA8, GL_R32F, GL_R32UI, GL_RGBA8};
    const GLenum format[4] = {GL_RGBA, GL_RED, GL_RED_INTEGER, GL_RGBA};
    const GLenum type[4] = {GL_UNSIGNED_BYTE, GL_FLOAT, GL_UNSIGNED_INT, GL_UNSIGNED_BYTE};
    for (int i = 0; i < 4; ++i) {
      glBindTexture(GL_TEXTURE_2D, tex[i]);
      glTexImage2D(GL_TEXTURE_2D, 0, internal[i], w, h, 0, format[i], type[i], nullptr);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + i, GL_TEXTURE_2D, tex[i], 0);
    }
    glGenRenderbuffers(1, &t.rb_depth);
    glBindRenderbuffer(GL_RENDERBUFFER, t.rb_depth);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, t.rb_depth);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      throw std::runtime_error("offscreen framebuffer incomplete");
    }
    t.w = w;
    t.h = h;
  }

  void SetCamera(GLuint prog, const Eigen::Isometry3d& X_WC, const sensors::Intrinsics& k) {
    const Eigen::Matrix3f R_CW = X_WC.rotation().transpose().cast<float>();
    const Eigen::Vector3f t_CW =
        (-(X_WC.rotation().transpose() * X_WC.translation())).cast<float>();
    glUseProgram(prog);
    glUniformMatrix3fv(glGetUniformLocation(prog, "u_R_CW"), 1, GL_FALSE, R_CW.data());
    glUniform3fv(glGetUniformLocation(prog, "u_t_CW"), 1, t_CW.data());
    const float W = static_cast<float>(k.width), H = static_cast<float>(k.height);
    glUniform4f(glGetUniformLocation(prog, "u_proj"), static_cast<float>(2 * k.fx / W),
                static_cast<float>(2 * (k.cx + 0.5) / W - 1), static_cast<float>(2 * k.fy / H),
                static_cast<float>(2 * (k.cy + 0.5) / H - 1));
    glUniform2f(glGetUniformLocation(prog, "u_zmap"), (kFar + kNear) / (kFar - kNear),
                -2 * kFar * kNear / (kFar - kNear));
    const GLint up = glGetUniformLocation(prog, "u_up_C");
    if (up >= 0) {
      const Eigen::Vector3f up_C = R_CW * Eigen::Vector3f::UnitZ();
      glUniform3fv(up, 1, up_C.data());
    }
  }

  void Draw(const Eigen::Isometry3d& X_WC, const sensors::Intrinsics& k, bool depth_only,
            const RenderRequest& req = {}) {
    if (const std::string err = k.Validate(); !err.empty()) {
      throw std::invalid_argument("render: bad intrinsics: " + err);
    }
    MakeCurrent();
    if (!depth_only && req.color && !lights.empty() && light_maps_stale) RenderLightMaps();
    cur = &targets[depth_only ? 1 : 0];
    EnsureFbo(*cur, k.width, k.height);
    glBindFramebuffer(GL_FRAMEBUFFER, cur->fbo);
    glViewport(0, 0, k.width, k.height);
    const GLenum all[4] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2,
                           GL_COLOR_ATTACHMENT3};
    const GLenum depth_bufs[4] = {GL_NONE, GL_COLOR_ATTACHMENT1, GL_NONE, GL_NONE};
    const bool normals = req.normals;
    GLenum bufs[4] = {req.color ? all[0] : GL_NONE, all[1], all[2], normals ? all[3] : GL_NONE};
    glDrawBuffers(4, depth_only ? depth_bufs : bufs);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);
    glDisable(GL_DITHER);
    const float zero[4] = {0, 0, 0, 0};
    const GLuint uzero[4] = {0, 0, 0, 0};
    const float one = 1.0f;
    glClearBufferfv(GL_DEPTH, 0, &one);
    glClearBufferfv(GL_COLOR, 1, zero);
    if (!depth_only) {
      glClearBufferfv(GL_COLOR, 0, zero);
      glClearBufferuiv(GL_COLOR, 2, uzero);
      glClearBufferfv(GL_COLOR, 3, zero);
    }
    const GLuint prog = depth_only                     ? depth_program
                        : req.color && !lights.empty() ? lit_program[normals]
                                                       : program[req.color][normals];
    SetCamera(prog, X_WC, k);
    if (!depth_only && req.color) SetLights(prog, X_WC);
    glBindVertexArray(vao);
    glDrawArrays(GL_TRIANGLES, 0, vertex_count);
    if (moving_count > 0) {
      glBindVertexArray(moving_vao);
      glDrawArrays(GL_TRIANGLES, 0, moving_count);
    }
    glFinish();
  }

  void Read(int attachment, GLenum format, GLenum type, void* dst) {
    glReadBuffer(GL_COLOR_ATTACHMENT0 + attachment);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, cur->w, cur->h, format, type, dst);
  }
};

Renderer::Renderer() : impl_(std::make_unique<Impl>()) {
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         24,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         3,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         3,
                         0};
  impl_->ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!impl_->ctx) throw std::runtime_error("OSMesa: cannot create an OpenGL 3.3 core context");
  impl_->dummy.assign(4 * 4 * 4, 0);
  impl_->MakeCurrent();
  for (int c = 0; c < 2; ++c) {
    for (int n = 0; n < 2; ++n) {
      const std::string defs = std::string("#version 330 core\n") +
                               (c ? "#define WITH_COLOR\n" : "") +
                               (n ? "#define WITH_NORMALS\n" : "");
      impl_->program[c][n] = Link(kVertexShader, defs + kFragmentShader);
    }
    // Lit colour is its own variant: the lighting code costs on llvmpipe even when unused.
    impl_->lit_program[c] = Link(
        kVertexShader, std::string("#version 330 core\n#define WITH_COLOR\n#define WITH_LIGHTS\n") +
                           (c ? "#define WITH_NORMALS\n" : "") + kFragmentShader);
  }
  impl_->depth_program = Link(kVertexShader, kDepthFragmentShader);
  glGenVertexArrays(1, &impl_->vao);
  glGenBuffers(1, &impl_->vbo);
  glGenVertexArrays(1, &impl_->moving_vao);
  glGenBuffers(1, &impl_->moving_vbo);
}

Renderer::~Renderer() {
  if (!impl_->ctx) return;
  impl_->MakeCurrent();
  for (auto& t : impl_->targets) Impl::Free(t);
  for (auto& t : impl_->light_maps) Impl::Free(t);
  glDeleteBuffers(1, &impl_->vbo);
  glDeleteVertexArrays(1, &impl_->vao);
  glDeleteBuffers(1, &impl_->moving_vbo);
  glDeleteVertexArrays(1, &impl_->moving_vao);
  for (auto& row : impl_->program) {
    for (GLuint p : row) glDeleteProgram(p);
  }
  for (GLuint p : impl_->lit_program) glDeleteProgram(p);
  glDeleteProgram(impl_->depth_program);
  OSMesaDestroyContext(impl_->ctx);
}

std::string Renderer::description() const {
  impl_->MakeCurrent();
  const auto* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return r ? r : "unknown";
}

namespace {
void ToVertices(const std::vector<scenes::Triangle>& tris,
                const std::vector<scenes::Material>& materials, std::vector<Vertex>& verts) {
  verts.clear();
  verts.reserve(tris.size() * 3);
  for (const auto& t : tris) {
    Eigen::Vector3f n = (t.v[1] - t.v[0]).cross(t.v[2] - t.v[0]);
    const float len = n.norm();
    n = len > 0 ? Eigen::Vector3f(n / len) : Eigen::Vector3f::UnitZ();
    const scenes::Material& m = materials.at(t.material);
    for (const auto& v : t.v) {
      Vertex x{};
      for (int i = 0; i < 3; ++i) {
        x.pos[i] = v[i];
        x.normal[i] = n[i];
        x.color[i] = m.color[i];
      }
      x.tex[0] = static_cast<float>(m.texture);
      x.tex[1] = m.texture_scale;
      x.label = static_cast<uint32_t>(t.cls) | (static_cast<uint32_t>(t.instance) << 8);
      x.gloss = m.gloss;
      verts.push_back(x);
    }
  }
}

// The vertex layout of the bound VAO and VBO.
void BindLayout() {
  const auto off = [](size_t o) { return reinterpret_cast<const void*>(o); };
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), off(offsetof(Vertex, pos)));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), off(offsetof(Vertex, normal)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), off(offsetof(Vertex, color)));
  glEnableVertexAttribArray(3);
  glVertexAttribPointer(3, 2, GL_FLOAT, GL_FALSE, sizeof(Vertex), off(offsetof(Vertex, tex)));
  glEnableVertexAttribArray(4);
  glVertexAttribIPointer(4, 1, GL_UNSIGNED_INT, sizeof(Vertex), off(offsetof(Vertex, label)));
  glEnableVertexAttribArray(5);
  glVertexAttribPointer(5, 1, GL_FLOAT, GL_FALSE, sizeof(Vertex), off(offsetof(Vertex, gloss)));
}
}  // namespace

void Renderer::Upload(const scenes::Scene& scene) {
  impl_->MakeCurrent();
  std::vector<Vertex> verts;
  ToVertices(scene.triangles, scene.materials, verts);
  glBindVertexArray(impl_->vao);
  glBindBuffer(GL_ARRAY_BUFFER, impl_->vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(verts.size() * sizeof(Vertex)),
               verts.data(), GL_STATIC_DRAW);
  BindLayout();
  impl_->vertex_count = static_cast<GLsizei>(verts.size());
  impl_->moving_count = 0;
  impl_->lights.assign(
      scene.lights.begin(),
      scene.lights.begin() + std::min<size_t>(scene.lights.size(), scenes::kMaxLights));
  impl_->RenderLightMaps();
}

void Renderer::SetMoving(const std::vector<scenes::Triangle>& triangles,
                         const std::vector<scenes::Material>& materials) {
  impl_->MakeCurrent();
  ToVertices(triangles, materials, impl_->moving_verts);
  glBindVertexArray(impl_->moving_vao);
  glBindBuffer(GL_ARRAY_BUFFER, impl_->moving_vbo);
  glBufferData(GL_ARRAY_BUFFER,
               static_cast<GLsizeiptr>(impl_->moving_verts.size() * sizeof(Vertex)),
               impl_->moving_verts.data(), GL_STREAM_DRAW);
  BindLayout();
  const bool had = impl_->moving_count > 0;
  impl_->moving_count = static_cast<GLsizei>(impl_->moving_verts.size());
  if (had || impl_->moving_count > 0) impl_->light_maps_stale = true;
}

void Renderer::Render(const Eigen::Isometry3d& X_WC, const sensors::Intrinsics& k,
                      const RenderRequest& req, RenderedView& out) {
  if (k.distorted()) {
    DistortionMap& m = impl_->distortion;
    if (!m.For(k)) m.Build(k);
    RenderedView& c = impl_->canvas_view;
    Render(X_WC, m.canvas, req, c);
    out.width = k.width;
    out.height = k.height;
    Remap(c.depth_m, m.src, 1, out.depth_m);
    Remap(c.rgb, m.src, 3, out.rgb);
    Remap(c.cls, m.src, 1, out.cls);
    Remap(c.instance, m.src, 1, out.instance);
    Remap(c.normal_C, m.src, 3, out.normal_C);
    Remap(c.cos_incidence, m.src, 1, out.cos_incidence);
    return;
  }
  impl_->Draw(X_WC, k, false, req);
  const size_t n = static_cast<size_t>(k.width) * k.height;
  out.width = k.width;
  out.height = k.height;
  out.depth_m.resize(n);
  impl_->Read(1, GL_RED, GL_FLOAT, out.depth_m.data());
  if (req.color) {
    out.rgb.resize(n * 3);
    impl_->Read(0, GL_RGB, GL_UNSIGNED_BYTE, out.rgb.data());
  } else {
    out.rgb.clear();
  }
  // The label attachment holds class | instance << 8 | round(255 |cos incidence|) << 24.
  const bool incidence = req.incidence || req.normals;
  if (req.labels || incidence) {
    impl_->label_buf.resize(n);
    impl_->Read(2, GL_RED_INTEGER, GL_UNSIGNED_INT, impl_->label_buf.data());
  }
  const uint32_t* __restrict lab = impl_->label_buf.data();
  if (req.labels) {
    out.cls.resize(n);
    out.instance.resize(n);
    uint8_t* __restrict cls = out.cls.data();
    uint16_t* __restrict inst = out.instance.data();
    for (size_t i = 0; i < n; ++i) {
      cls[i] = static_cast<uint8_t>(lab[i] & 0xff);
      inst[i] = static_cast<uint16_t>(lab[i] >> 8);
    }
  } else {
    out.cls.clear();
    out.instance.clear();
  }
  if (incidence) {
    out.cos_incidence.resize(n);
    float* __restrict ci = out.cos_incidence.data();
    for (size_t i = 0; i < n; ++i) {
      ci[i] = static_cast<float>(static_cast<int32_t>(lab[i] >> 24)) * (1.0f / 255.0f);
    }
  } else {
    out.cos_incidence.clear();
  }
  if (req.normals) {
    // RGBA is the attachment's own layout, so the read is a copy (RGB would convert).
    impl_->normal_buf.resize(n * 4);
    impl_->Read(3, GL_RGBA, GL_UNSIGNED_BYTE, impl_->normal_buf.data());
    const uint8_t* __restrict src = impl_->normal_buf.data();
    out.normal_C.resize(n * 3);
    float* __restrict dst = out.normal_C.data();
    for (size_t i = 0; i < n; ++i) {
      for (int c = 0; c < 3; ++c) dst[3 * i + c] = src[4 * i + c] * (1.0f / 127.5f) - 1.0f;
    }
  } else {
    out.normal_C.clear();
  }
}

void Renderer::RenderDepth(const Eigen::Isometry3d& X_WC, const sensors::Intrinsics& k,
                           std::vector<float>& depth_m) {
  impl_->Draw(X_WC, k, true);
  depth_m.resize(static_cast<size_t>(k.width) * k.height);
  impl_->Read(1, GL_RED, GL_FLOAT, depth_m.data());
}

Eigen::Isometry3d CameraPoseFromBody(const Eigen::Vector3d& p_W, double roll, double pitch,
                                     double yaw) {
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() = sensors::RotationFromRpy(roll, pitch, yaw) * sensors::OpticalFromBody();
  X_WC.translation() = p_W;
  return X_WC;
}

}  // namespace wayfind::sim
