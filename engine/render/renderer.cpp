// The only translation unit of arvo_render that calls OpenGL.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#include "engine/render/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include <stb_easy_font.h>

namespace arvo::render {

namespace {

// One tapered capsule (or disc, or line) in pixel space; the fragment shader turns its exact
// signed distance into coverage, which is the anti-aliasing.
struct ShapeInstance {
  float ax, ay, bx, by;  // end centres (px)
  float ra, rb;          // end radii (px)
  float inset;           // px: shrinks the shape (fill inside an outline)
  float ring;            // px: > 0 draws only a band of this width on the boundary
  std::uint8_t rgba[4];
};
static_assert(sizeof(ShapeInstance) == 36, "instance layout is uploaded as is");

struct SolidVertex {
  float x, y;  // px
  std::uint8_t rgba[4];
};
static_assert(sizeof(SolidVertex) == 12, "vertex layout is uploaded as is");

struct DrawCommand {
  bool shapes;  // true: ShapeInstance range, false: SolidVertex triangle range
  std::uint32_t first;
  std::uint32_t count;
};

const char* kShapeVs = R"(#version 330 core
layout(location = 0) in vec2 corner;
layout(location = 1) in vec4 ends;
layout(location = 2) in vec2 radii;
layout(location = 3) in vec2 style;
layout(location = 4) in vec4 colour;
uniform vec2 u_viewport;
out vec2 v_p;
flat out vec4 v_ends;
flat out vec2 v_radii;
flat out vec2 v_style;
flat out vec4 v_colour;
void main() {
  vec2 a = ends.xy, b = ends.zw;
  vec2 d = b - a;
  float len = length(d);
  vec2 u = len > 1e-4 ? d / len : vec2(1.0, 0.0);
  vec2 n = vec2(-u.y, u.x);
  float margin = 1.5 + 0.5 * style.y;
  float half_w = max(radii.x, radii.y) + margin;
  float s = mix(-radii.x - margin, len + radii.y + margin, 0.5 * corner.x + 0.5);
  vec2 p = a + u * s + n * (corner.y * half_w);
  v_p = p;
  v_ends = ends;
  v_radii = radii;
  v_style = style;
  v_colour = colour;
  gl_Position = vec4(2.0 * p.x / u_viewport.x - 1.0, 1.0 - 2.0 * p.y / u_viewport.y, 0.0, 1.0);
}
)";

// Signed distance to the convex hull of two discs (Inigo Quilez's uneven capsule), exact.
const char* kShapeFs = R"(#version 330 core
in vec2 v_p;
flat in vec4 v_ends;
flat in vec2 v_radii;
flat in vec2 v_style;
flat in vec4 v_colour;
out vec4 frag;
float sdUnevenCapsule(vec2 p, vec2 pa, vec2 pb, float ra, float rb) {
  vec2 d = pb - pa;
  float h = dot(d, d);
  float dr = ra - rb;
  if (h <= dr * dr + 1e-6) {
    // One disc contains the other (or a single disc).
    return ra >= rb ? length(p - pa) - ra : length(p - pb) - rb;
  }
  p -= pa;
  vec2 q = vec2(dot(p, vec2(d.y, -d.x)), dot(p, d)) / h;
  q.x = abs(q.x);
  vec2 c = vec2(sqrt(h - dr * dr), dr);
  float k = c.x * q.y - c.y * q.x;
  float m = dot(c, q);
  float n = dot(q, q);
  if (k < 0.0) return sqrt(h * n) - ra;
  if (k > c.x) return sqrt(h * (n + 1.0 - 2.0 * q.y)) - rb;
  return m - ra;
}
void main() {
  float sd = sdUnevenCapsule(v_p, v_ends.xy, v_ends.zw, v_radii.x, v_radii.y) + v_style.x;
  float cov = v_style.y > 0.0 ? clamp(0.5 * v_style.y + 0.5 - abs(sd), 0.0, 1.0)
                              : clamp(0.5 - sd, 0.0, 1.0);
  if (cov <= 0.0) discard;
  frag = vec4(v_colour.rgb, v_colour.a * cov);
}
)";

const char* kSolidVs = R"(#version 330 core
layout(location = 0) in vec2 pos;
layout(location = 1) in vec4 colour;
uniform vec2 u_viewport;
out vec4 v_colour;
void main() {
  v_colour = colour;
  gl_Position = vec4(2.0 * pos.x / u_viewport.x - 1.0, 1.0 - 2.0 * pos.y / u_viewport.y, 0.0, 1.0);
}
)";

const char* kSolidFs = R"(#version 330 core
in vec4 v_colour;
out vec4 frag;
void main() { frag = v_colour; }
)";

std::uint8_t toByte(float v) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.f, 1.f) * 255.f));
}

Rgba mixColour(const Rgba& a, const Rgba& b, float t) {
  return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t,
          a.a + (b.a - a.a) * t};
}

Rgba darker(const Rgba& c, float f) { return {c.r * f, c.g * f, c.b * f, c.a}; }

GLuint compileShader(GLenum kind, const char* src, std::string* error) {
  const GLuint s = glCreateShader(kind);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {0};
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    if (error) *error = std::string("shader compile failed: ") + log;
    glDeleteShader(s);
    return 0;
  }
  return s;
}

GLuint linkProgram(const char* vs, const char* fs, std::string* error) {
  const GLuint v = compileShader(GL_VERTEX_SHADER, vs, error);
  if (!v) return 0;
  const GLuint f = compileShader(GL_FRAGMENT_SHADER, fs, error);
  if (!f) {
    glDeleteShader(v);
    return 0;
  }
  const GLuint p = glCreateProgram();
  glAttachShader(p, v);
  glAttachShader(p, f);
  glLinkProgram(p);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {0};
    glGetProgramInfoLog(p, sizeof log, nullptr, log);
    if (error) *error = std::string("shader link failed: ") + log;
    glDeleteProgram(p);
    return 0;
  }
  return p;
}

/// "Nice" scale-bar length: 1, 2 or 5 times a power of ten, at most `max_m`.
double niceLength(double max_m) {
  const double p = std::pow(10.0, std::floor(std::log10(max_m)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * p <= max_m) return m * p;
  return p;
}

}  // namespace

struct Renderer::Impl {
  bool ready = false;
  GLuint shape_prog = 0, solid_prog = 0;
  GLint shape_viewport = -1, solid_viewport = -1;
  GLuint shape_vao = 0, solid_vao = 0;
  GLuint corner_vbo = 0, instance_vbo = 0, solid_vbo = 0;

  // Per-frame CPU buffers, reused (no allocation once warm).
  std::vector<ShapeInstance> shapes;
  std::vector<SolidVertex> solids;
  std::vector<DrawCommand> commands;
  std::vector<char> text_buffer;
  std::vector<Vec2> scratch_points;

  // Current frame mapping.
  Camera cam;

  std::array<float, 2> px(Vec2 p) const {
    const auto q = cam.toPixel(p);
    return {static_cast<float>(q[0]), static_cast<float>(q[1])};
  }

  void beginLayer(bool shape_layer) {
    if (!commands.empty() && commands.back().shapes == shape_layer) return;
    const std::uint32_t first = static_cast<std::uint32_t>(shape_layer ? shapes.size() : solids.size());
    commands.push_back({shape_layer, first, 0});
  }
  void endLayer() {
    if (commands.empty()) return;
    DrawCommand& c = commands.back();
    c.count = static_cast<std::uint32_t>(c.shapes ? shapes.size() : solids.size()) - c.first;
  }
  void useShapes() {
    endLayer();
    beginLayer(true);
  }
  void useSolids() {
    endLayer();
    beginLayer(false);
  }

  void shapePx(float ax, float ay, float bx, float by, float ra, float rb, const Rgba& c,
               float inset = 0.f, float ring = 0.f) {
    ShapeInstance s{ax, ay, bx, by, ra, rb, inset, ring,
                    {toByte(c.r), toByte(c.g), toByte(c.b), toByte(c.a)}};
    shapes.push_back(s);
  }
  /// A world tuple (radii in metres) as a shape.
  void tuple(const Tuple& t, const Rgba& c, float inset) {
    const auto a = px(t.a.c), b = px(t.b.c);
    const float k = static_cast<float>(cam.pixels_per_metre);
    shapePx(a[0], a[1], b[0], b[1], static_cast<float>(t.a.r) * k, static_cast<float>(t.b.r) * k,
            c, inset);
  }
  /// A world segment drawn with a constant pixel width.
  void line(Vec2 a, Vec2 b, float width_px, const Rgba& c) {
    const auto pa = px(a), pb = px(b);
    shapePx(pa[0], pa[1], pb[0], pb[1], 0.5f * width_px, 0.5f * width_px, c);
  }
  void linePx(float ax, float ay, float bx, float by, float width_px, const Rgba& c) {
    shapePx(ax, ay, bx, by, 0.5f * width_px, 0.5f * width_px, c);
  }

  void triangle(std::array<float, 2> a, std::array<float, 2> b, std::array<float, 2> c,
                const Rgba& col) {
    const std::uint8_t k[4] = {toByte(col.r), toByte(col.g), toByte(col.b), toByte(col.a)};
    for (const auto& p : {a, b, c}) solids.push_back({p[0], p[1], {k[0], k[1], k[2], k[3]}});
  }
  void rectPx(float x0, float y0, float x1, float y1, const Rgba& col) {
    triangle({x0, y0}, {x1, y0}, {x1, y1}, col);
    triangle({x0, y0}, {x1, y1}, {x0, y1}, col);
  }

  float textWidth(const std::string& s, float scale) {
    return static_cast<float>(stb_easy_font_width(const_cast<char*>(s.c_str()))) * scale;
  }
  /// Text whose top-left corner is at (x, y) px, as solid quads (stb_easy_font).
  void text(float x, float y, const std::string& s, float scale, const Rgba& col) {
    const std::size_t need = 300 * s.size() + 64;
    if (text_buffer.size() < need) text_buffer.resize(need);
    unsigned char c[4] = {255, 255, 255, 255};
    const int quads = stb_easy_font_print(0.f, 0.f, const_cast<char*>(s.c_str()), c,
                                          text_buffer.data(), static_cast<int>(text_buffer.size()));
    struct FontVertex {
      float x, y, z;
      unsigned char c[4];
    };
    const auto* v = reinterpret_cast<const FontVertex*>(text_buffer.data());
    for (int q = 0; q < quads; ++q) {
      const FontVertex* quad = v + 4 * q;
      std::array<float, 2> p[4];
      for (int i = 0; i < 4; ++i) p[i] = {x + quad[i].x * scale, y + quad[i].y * scale};
      triangle(p[0], p[1], p[2], col);
      triangle(p[0], p[2], p[3], col);
    }
  }
};

Renderer::Renderer() : impl_(std::make_unique<Impl>()) {}

Renderer::~Renderer() {
  if (impl_ && impl_->ready) shutdown();
}

bool Renderer::initialised() const { return impl_->ready; }

bool Renderer::init(std::string* error) {
  if (impl_->ready) return true;
  const GLubyte* version = glGetString(GL_VERSION);
  if (!version) {
    if (error) *error = "no current OpenGL context (glGetString(GL_VERSION) returned NULL)";
    return false;
  }
  Impl& m = *impl_;
  m.shape_prog = linkProgram(kShapeVs, kShapeFs, error);
  if (!m.shape_prog) return false;
  m.solid_prog = linkProgram(kSolidVs, kSolidFs, error);
  if (!m.solid_prog) {
    glDeleteProgram(m.shape_prog);
    return false;
  }
  m.shape_viewport = glGetUniformLocation(m.shape_prog, "u_viewport");
  m.solid_viewport = glGetUniformLocation(m.solid_prog, "u_viewport");

  glGenVertexArrays(1, &m.shape_vao);
  glGenVertexArrays(1, &m.solid_vao);
  glGenBuffers(1, &m.corner_vbo);
  glGenBuffers(1, &m.instance_vbo);
  glGenBuffers(1, &m.solid_vbo);

  glBindVertexArray(m.shape_vao);
  const float corners[8] = {-1, -1, 1, -1, -1, 1, 1, 1};
  glBindBuffer(GL_ARRAY_BUFFER, m.corner_vbo);
  glBufferData(GL_ARRAY_BUFFER, sizeof corners, corners, GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
  for (GLuint a = 1; a <= 4; ++a) {
    glEnableVertexAttribArray(a);
    glVertexAttribDivisor(a, 1);
  }

  glBindVertexArray(m.solid_vao);
  glBindBuffer(GL_ARRAY_BUFFER, m.solid_vbo);
  glEnableVertexAttribArray(0);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(SolidVertex), nullptr);
  glVertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(SolidVertex),
                        reinterpret_cast<const void*>(offsetof(SolidVertex, rgba)));
  glBindVertexArray(0);

  const GLenum err = glGetError();
  if (err != GL_NO_ERROR) {
    if (error) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "OpenGL error 0x%04x during set-up", err);
      *error = buf;
    }
    m.ready = true;
    shutdown();
    return false;
  }
  m.ready = true;
  return true;
}

void Renderer::shutdown() {
  Impl& m = *impl_;
  if (!m.ready) return;
  glDeleteBuffers(1, &m.corner_vbo);
  glDeleteBuffers(1, &m.instance_vbo);
  glDeleteBuffers(1, &m.solid_vbo);
  glDeleteVertexArrays(1, &m.shape_vao);
  glDeleteVertexArrays(1, &m.solid_vao);
  glDeleteProgram(m.shape_prog);
  glDeleteProgram(m.solid_prog);
  m = Impl{};
}

void Renderer::draw(const RenderScene& scene, const Camera& camera, const RenderStyle& style) {
  Impl& m = *impl_;
  if (!m.ready) return;
  m.cam = camera;
  m.shapes.clear();
  m.solids.clear();
  m.commands.clear();
  const float W = static_cast<float>(camera.width), H = static_cast<float>(camera.height);
  const float ppm = static_cast<float>(camera.pixels_per_metre);
  const float ts = style.text_scale > 0.f
                       ? style.text_scale
                       : std::max(1.f, std::round(static_cast<float>(camera.height) / 400.f));
  const Rgba ink{0.12f, 0.12f, 0.12f, 1.f};
  const Rgba goal_red{0.85f, 0.10f, 0.10f, 1.f};

  // 1. Background outside the scene rectangle (the clear colour is the ground colour: a
  // full-screen rectangle would cost llvmpipe ~4 ms a frame), obstacles, overlay polygons.
  m.useSolids();
  if (scene.bounds) {
    const auto a = m.px(scene.bounds->min), b = m.px(scene.bounds->max);
    const float x0 = std::clamp(a[0], 0.f, W), x1 = std::clamp(b[0], 0.f, W);
    const float y0 = std::clamp(b[1], 0.f, H), y1 = std::clamp(a[1], 0.f, H);
    if (y0 > 0.f) m.rectPx(0.f, 0.f, W, y0, style.background);
    if (y1 < H) m.rectPx(0.f, y1, W, H, style.background);
    if (x0 > 0.f) m.rectPx(0.f, y0, x0, y1, style.background);
    if (x1 < W) m.rectPx(x1, y0, W, y1, style.background);
  }
  const Rgba obstacle_fill{0.62f, 0.62f, 0.64f, 1.f};
  for (const auto& tri : scene.obstacle_triangles)
    m.triangle(m.px(tri[0]), m.px(tri[1]), m.px(tri[2]), obstacle_fill);
  for (const OverlayPolygon& poly : scene.overlay_polygons) {
    if (poly.vertices.size() < 3) continue;
    // Fan triangulation: the overlay polygons (fans, free space) are convex or star-shaped
    // about their first vertex.
    const auto p0 = m.px(poly.vertices[0]);
    for (std::size_t i = 1; i + 1 < poly.vertices.size(); ++i)
      m.triangle(p0, m.px(poly.vertices[i]), m.px(poly.vertices[i + 1]), poly.colour);
  }

  // 2. Shapes in the world: obstacle edges, overlays, trails, goals' markers, agents, marks.
  m.useShapes();
  const Rgba obstacle_edge{0.35f, 0.35f, 0.37f, 1.f};
  for (const Polygon& poly : scene.obstacles) {
    const std::size_t n = poly.vertices.size();
    for (std::size_t i = 0; i < n; ++i)
      m.line(poly.vertices[i], poly.vertices[(i + 1) % n], 1.5f, obstacle_edge);
  }
  for (const OverlayDisk& d : scene.overlay_disks) {
    const auto c = m.px(d.circle.c);
    const float r = static_cast<float>(d.circle.r) * ppm;
    m.shapePx(c[0], c[1], c[0], c[1], r, r, d.colour, 0.f, d.filled ? 0.f : std::max(0.5f, d.ring_px));
  }
  for (const OverlayLine& l : scene.overlay_lines) m.line(l.a, l.b, l.width_px, l.colour);

  // Trails: opaque, fading towards the ground colour with age (no alpha build-up at joints);
  // points closer than 2 px to the last kept one are skipped.
  for (const RenderTrail& tr : scene.trails) {
    const Rgba base = tr.type_index >= 0 && static_cast<std::size_t>(tr.type_index) < scene.types.size()
                          ? mixColour(scene.types[tr.type_index].colour, style.ground, 0.15f)
                          : Rgba{0.5f, 0.5f, 0.5f, 1.f};
    std::array<float, 2> last{};
    float last_age = 0.f;
    bool have_last = false;
    for (std::uint32_t i = 0; i < tr.point_count; ++i) {
      const TrailPoint& tp = scene.trail_points[tr.first_point + i];
      const auto p = m.px(tp.p);
      const bool final_point = i + 1 == tr.point_count;
      if (have_last) {
        const float dx = p[0] - last[0], dy = p[1] - last[1];
        if (dx * dx + dy * dy < 4.f && !final_point) continue;
        const float age = 0.5f * (tp.age + last_age);
        Rgba c = mixColour(base, style.ground, 0.75f * age);
        c.a = 1.f;
        m.linePx(last[0], last[1], p[0], p[1], 2.f, c);
      }
      last = p;
      last_age = tp.age;
      have_last = true;
    }
  }
  if (style.goals) {
    for (const RenderAgent& a : scene.agents) {
      if (!a.has_goal) continue;
      const auto g = m.px(a.goal);
      m.shapePx(g[0], g[1], g[0], g[1], 3.f, 3.f, goal_red, 0.f, 1.5f);
    }
  }
  // Agents: per agent, every tuple in the outline colour, then every tuple inset by the outline
  // width in the fill colour, so the outline follows the union's boundary only.
  for (const RenderAgent& a : scene.agents) {
    const Rgba fill = a.type_index >= 0 && static_cast<std::size_t>(a.type_index) < scene.types.size()
                          ? scene.types[a.type_index].colour
                          : Rgba{0.5f, 0.5f, 0.5f, 1.f};
    const Rgba edge = darker(fill, 0.55f);
    for (std::uint32_t i = 0; i < a.tuple_count; ++i)
      m.tuple(scene.tuples[a.first_tuple + i], edge, 0.f);
    for (std::uint32_t i = 0; i < a.tuple_count; ++i)
      m.tuple(scene.tuples[a.first_tuple + i], fill, style.outline_px);
    if (style.headings) {
      // A tick on the front half only: the body's centre keeps its fill colour.
      const auto c = m.px(a.centre), n = m.px(a.nose);
      const float dx = n[0] - c[0], dy = n[1] - c[1];
      if (dx * dx + dy * dy >= 64.f)
        m.linePx(c[0] + 0.45f * dx, c[1] + 0.45f * dy, c[0] + 0.85f * dx, c[1] + 0.85f * dy,
                 std::max(1.5f, style.outline_px), edge);
    }
  }
  if (style.goals) {
    // Red arrows from the agent's front towards its goal.
    for (const RenderAgent& a : scene.agents) {
      if (!a.has_goal) continue;
      const auto c = m.px(a.centre), n = m.px(a.nose), g = m.px(a.goal);
      float dx = g[0] - c[0], dy = g[1] - c[1];
      const float dist = std::sqrt(dx * dx + dy * dy);
      if (dist < 1e-3f) continue;
      dx /= dist;
      dy /= dist;
      const float body = std::hypot(n[0] - c[0], n[1] - c[1]);
      const float len = std::min(std::max(0.f, dist - body), std::max(12.f * ts, 1.0f * body));
      if (len < 6.f) continue;
      // Shaft plus a chevron: two short anti-aliased strokes at +-28 degrees.
      const float head = std::min(4.f * ts + 3.f, 0.5f * len);
      const float sx = n[0], sy = n[1];
      const float tx = sx + dx * len, ty = sy + dy * len;
      const float c28 = 0.883f, s28 = 0.469f;
      m.linePx(sx, sy, tx, ty, 1.5f, goal_red);
      m.linePx(tx, ty, tx - head * (c28 * dx - s28 * dy), ty - head * (s28 * dx + c28 * dy), 1.5f,
               goal_red);
      m.linePx(tx, ty, tx - head * (c28 * dx + s28 * dy), ty - head * (-s28 * dx + c28 * dy), 1.5f,
               goal_red);
    }
  }
  // Over the agents: tyres and figure marks, then the overlay points.
  if (!scene.overlay_polygons_top.empty()) {
    m.useSolids();
    for (const OverlayPolygon& poly : scene.overlay_polygons_top) {
      if (poly.vertices.size() < 3) continue;
      const auto p0 = m.px(poly.vertices[0]);
      for (std::size_t i = 1; i + 1 < poly.vertices.size(); ++i)
        m.triangle(p0, m.px(poly.vertices[i]), m.px(poly.vertices[i + 1]), poly.colour);
    }
  }
  if (!scene.overlay_lines_top.empty()) {
    m.useShapes();
    for (const OverlayLine& l : scene.overlay_lines_top) m.line(l.a, l.b, l.width_px, l.colour);
  }
  m.useShapes();
  for (const OverlayPoint& p : scene.overlay_points) {
    const auto c = m.px(p.p);
    m.shapePx(c[0], c[1], c[0], c[1], p.radius_px, p.radius_px, p.colour);
  }

  // 3. Labels and the HUD: legend, clock, scale bar, caption.
  m.useSolids();
  for (const OverlayLabel& l : scene.overlay_labels) {
    const auto p = m.px(l.p);
    const float ls = l.scale > 0.f ? l.scale : std::max(1.f, ts - 1.f);
    m.text(p[0] + 2.f, p[1] - 4.f * ls, l.text, ls, l.colour);
  }
  const float pad = 6.f * ts, row = 11.f * ts;
  std::vector<int> legend_rows;
  for (std::size_t i = 0; i < scene.types.size(); ++i)
    if (i < scene.type_present.size() && scene.type_present[i]) legend_rows.push_back(static_cast<int>(i));
  float legend_w = 0.f;
  if (style.legend && !legend_rows.empty()) {
    for (int i : legend_rows) legend_w = std::max(legend_w, m.textWidth(scene.types[i].name, ts));
    legend_w += row + 3.f * pad;
    const float legend_h = row * static_cast<float>(legend_rows.size()) + 2.f * pad;
    m.rectPx(pad - 1.f, pad - 1.f, pad + legend_w + 1.f, pad + legend_h + 1.f, {0.6f, 0.6f, 0.6f, 1.f});
    m.rectPx(pad, pad, pad + legend_w, pad + legend_h, {1.f, 1.f, 1.f, 0.92f});
    for (std::size_t k = 0; k < legend_rows.size(); ++k)
      m.text(pad * 2.f + row, pad * 2.f + row * static_cast<float>(k) - 1.f * ts,
             scene.types[legend_rows[k]].name, ts, ink);
  }
  if (style.clock) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "t = %.2f s", scene.time);
    m.text(pad, H - pad - 8.f * ts, buf, ts, ink);
  }
  float bar_px = 0.f;
  double bar_m = 0.0;
  if (style.scale_bar && ppm > 0.f) {
    bar_m = niceLength(std::min(0.2 * W, 160.0 * ts) / ppm);
    bar_px = static_cast<float>(bar_m) * ppm;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g m", bar_m);
    const std::string label = buf;
    m.text(W - pad - 0.5f * bar_px - 0.5f * m.textWidth(label, ts), H - pad - 16.f * ts, label,
           ts, ink);
  }
  if (!scene.caption.empty())
    m.text(W - pad - m.textWidth(scene.caption, ts), pad, scene.caption, ts, ink);

  // 4. HUD shapes over the legend box: swatches and the scale bar.
  m.useShapes();
  if (style.legend && !legend_rows.empty()) {
    for (std::size_t k = 0; k < legend_rows.size(); ++k) {
      const Rgba& c = scene.types[legend_rows[k]].colour;
      const float cx = pad * 2.f + 0.4f * row, cy = pad * 2.f + row * static_cast<float>(k) + 2.5f * ts;
      const float r = 0.36f * row;
      m.shapePx(cx, cy, cx, cy, r, r, darker(c, 0.55f));
      m.shapePx(cx, cy, cx, cy, r, r, c, style.outline_px);
    }
  }
  if (bar_px > 0.f) {
    const float x1 = W - pad, x0 = x1 - bar_px, y = H - pad - 3.f * ts;
    m.linePx(x0, y, x1, y, 2.f * ts, ink);
    m.linePx(x0, y - 3.f * ts, x0, y + 1.f * ts, 1.5f * ts, ink);
    m.linePx(x1, y - 3.f * ts, x1, y + 1.f * ts, 1.5f * ts, ink);
  }
  m.endLayer();

  // Upload and draw, in command order.
  glViewport(0, 0, camera.width, camera.height);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glDisable(GL_SCISSOR_TEST);
  glEnable(GL_BLEND);
  // Separate alpha factors keep the framebuffer opaque (PNG alpha = 1).
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  if (style.clear) {
    glClearColor(style.ground.r, style.ground.g, style.ground.b, 1.f);
    glClear(GL_COLOR_BUFFER_BIT);
  }
  glBindBuffer(GL_ARRAY_BUFFER, m.instance_vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(m.shapes.size() * sizeof(ShapeInstance)),
               m.shapes.empty() ? nullptr : m.shapes.data(), GL_STREAM_DRAW);
  glBindBuffer(GL_ARRAY_BUFFER, m.solid_vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(m.solids.size() * sizeof(SolidVertex)),
               m.solids.empty() ? nullptr : m.solids.data(), GL_STREAM_DRAW);

  glUseProgram(m.solid_prog);
  glUniform2f(m.solid_viewport, W, H);
  glUseProgram(m.shape_prog);
  glUniform2f(m.shape_viewport, W, H);
  for (const DrawCommand& c : m.commands) {
    if (c.count == 0) continue;
    if (c.shapes) {
      glUseProgram(m.shape_prog);
      glBindVertexArray(m.shape_vao);
      glBindBuffer(GL_ARRAY_BUFFER, m.instance_vbo);
      // GL 3.3 has no base instance: point the per-instance attributes at the range.
      const std::size_t base = static_cast<std::size_t>(c.first) * sizeof(ShapeInstance);
      auto at = [base](std::size_t off) { return reinterpret_cast<const void*>(base + off); };
      glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(ShapeInstance), at(offsetof(ShapeInstance, ax)));
      glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, sizeof(ShapeInstance), at(offsetof(ShapeInstance, ra)));
      glVertexAttribPointer(3, 2, GL_FLOAT, GL_FALSE, sizeof(ShapeInstance), at(offsetof(ShapeInstance, inset)));
      glVertexAttribPointer(4, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(ShapeInstance), at(offsetof(ShapeInstance, rgba)));
      glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, static_cast<GLsizei>(c.count));
    } else {
      glUseProgram(m.solid_prog);
      glBindVertexArray(m.solid_vao);
      glDrawArrays(GL_TRIANGLES, static_cast<GLint>(c.first), static_cast<GLsizei>(c.count));
    }
  }
  glBindVertexArray(0);
}

void Renderer::readPixelsRgba(int width, int height, std::uint8_t* out) {
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, out);
}

std::string Renderer::glVersion() {
  const GLubyte* s = glGetString(GL_VERSION);
  return s ? reinterpret_cast<const char*>(s) : "";
}

std::string Renderer::glRenderer() {
  const GLubyte* s = glGetString(GL_RENDERER);
  return s ? reinterpret_cast<const char*>(s) : "";
}

}  // namespace arvo::render
