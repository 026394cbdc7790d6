#include "render/renderer.h"

#include <GL/gl.h>
#include <GL/osmesa.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <string>

#include "sim/dynamics.h"

// Mesa keeps a few allocations of OSMesaMakeCurrent for the life of the process; they are not
// ours, so LeakSanitizer (the dev preset) is told to ignore them.
extern "C" const char* __lsan_default_suppressions() { return "leak:libOSMesa.so\n"; }

namespace adb::render {
namespace {

using Eigen::Vector3d;

constexpr double kPi = 3.141592653589793;
constexpr int kSlices = 32;  // around cylinders and spheres
constexpr int kStacks = 16;  // pole to pole on spheres

std::mutex& RenderMutex() {
  static std::mutex mu;
  return mu;
}

OSMesaContext CreateContext() {
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         24,
                         OSMESA_STENCIL_BITS,
                         8,
                         OSMESA_PROFILE,
                         OSMESA_COMPAT_PROFILE,
                         0};
  OSMesaContext ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (ctx == nullptr) ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  return ctx;
}

void SetColor(const Color& c, float alpha = 1.0f) { glColor4f(c.r, c.g, c.b, alpha); }

void MultMatrix(const Eigen::Isometry3d& X) {
  const Eigen::Matrix4d m = X.matrix();
  glMultMatrixd(m.data());
}

// a frame whose z axis points along `dir` (unit), at `origin`
Eigen::Isometry3d FrameAlong(const Vector3d& origin, const Vector3d& dir) {
  const Vector3d z = dir.normalized();
  const Vector3d helper = std::abs(z.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  const Vector3d x = helper.cross(z).normalized();
  const Vector3d y = z.cross(x);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = x;
  X.linear().col(1) = y;
  X.linear().col(2) = z;
  X.translation() = origin;
  return X;
}

// the unit sphere at the origin
void DrawUnitSphere() {
  for (int i = 0; i < kStacks; ++i) {
    const double t0 = kPi * i / kStacks - 0.5 * kPi, t1 = kPi * (i + 1) / kStacks - 0.5 * kPi;
    glBegin(GL_QUAD_STRIP);
    for (int j = 0; j <= kSlices; ++j) {
      const double p = 2.0 * kPi * j / kSlices;
      for (const double t : {t1, t0}) {
        const double x = std::cos(t) * std::cos(p), y = std::cos(t) * std::sin(p), z = std::sin(t);
        glNormal3d(x, y, z);
        glVertex3d(x, y, z);
      }
    }
    glEnd();
  }
}

// the unit cylinder around z from z = 0 to z = 1, with optional end discs
void DrawUnitCylinder(bool caps) {
  glBegin(GL_QUAD_STRIP);
  for (int j = 0; j <= kSlices; ++j) {
    const double p = 2.0 * kPi * j / kSlices;
    glNormal3d(std::cos(p), std::sin(p), 0.0);
    glVertex3d(std::cos(p), std::sin(p), 1.0);
    glVertex3d(std::cos(p), std::sin(p), 0.0);
  }
  glEnd();
  if (!caps) return;
  for (const double z : {0.0, 1.0}) {
    glBegin(GL_TRIANGLE_FAN);
    glNormal3d(0.0, 0.0, z > 0.5 ? 1.0 : -1.0);
    glVertex3d(0.0, 0.0, z);
    for (int j = 0; j <= kSlices; ++j) {
      const double p = 2.0 * kPi * (z > 0.5 ? j : kSlices - j) / kSlices;
      glVertex3d(std::cos(p), std::sin(p), z);
    }
    glEnd();
  }
}

void DrawSphere(const Vector3d& c, double r) {
  glPushMatrix();
  glTranslated(c.x(), c.y(), c.z());
  glScaled(r, r, r);
  DrawUnitSphere();
  glPopMatrix();
}

// a cylinder of radius r from a to b
void DrawCylinder(const Vector3d& a, const Vector3d& b, double r, bool caps) {
  const double len = (b - a).norm();
  if (len < 1e-9) return;
  glPushMatrix();
  MultMatrix(FrameAlong(a, b - a));
  glScaled(r, r, len);
  DrawUnitCylinder(caps);
  glPopMatrix();
}

// an axis-aligned cube of edge e centred at c
void DrawCube(const Vector3d& c, double e) {
  const double h = 0.5 * e;
  static const int faces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1},
                                  {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
  static const double normals[6][3] = {{-1, 0, 0}, {1, 0, 0},  {0, -1, 0},
                                       {0, 1, 0},  {0, 0, -1}, {0, 0, 1}};
  glBegin(GL_QUADS);
  for (int f = 0; f < 6; ++f) {
    glNormal3dv(normals[f]);
    for (int k = 0; k < 4; ++k) {
      const int v = faces[f][k];
      glVertex3d(c.x() + ((v & 4) ? h : -h), c.y() + ((v & 2) ? h : -h),
                 c.z() + ((v & 1) ? h : -h));
    }
  }
  glEnd();
}

// the solid parts of the arm (links, joints, payloads) in the world frame; `shade` false draws
// them in the current colour only (the shadow pass)
void DrawArm(const ArmScene& scene, const FrameState& frame,
             const std::vector<Eigen::Isometry3d>& X_WL, bool shade) {
  const sim::ArmModel& arm = scene.model();
  const Palette& pal = scene.palette;
  const double r = scene.link_radius();
  auto color = [&](const Color& c) {
    if (shade) SetColor(c);
  };
  // pedestal
  color(pal.pedestal);
  DrawCylinder(Vector3d(0, 0, 0), Vector3d(0, 0, 0.6 * r), 2.4 * r, true);
  // links as capsules
  color(pal.link);
  for (const Segment& s : scene.segments()) {
    glPushMatrix();
    if (s.link >= 0) MultMatrix(X_WL[s.link]);
    DrawCylinder(s.a, s.b, r, false);
    DrawSphere(s.a, r);
    DrawSphere(s.b, r);
    glPopMatrix();
  }
  // joints: dark rings along their axes; the end effector: a dark flange
  color(pal.joint);
  for (int i = 0; i < arm.nq; ++i) {
    glPushMatrix();
    MultMatrix(X_WL[i]);
    const Vector3d axis = arm.joints[i].axis.normalized();
    DrawCylinder(-0.8 * r * axis, 0.8 * r * axis, 1.18 * r, true);
    glPopMatrix();
  }
  glPushMatrix();
  MultMatrix(X_WL[arm.nq - 1] * arm.X_LE);
  DrawCylinder(Vector3d(0, 0, -0.35 * r), Vector3d(0, 0, 0.35 * r), 1.1 * r, true);
  glPopMatrix();
  // payloads: cubes of water's density at their centres of mass
  color(pal.payload);
  for (const sim::Payload& p : frame.payloads) {
    const double e = PayloadCubeEdge(p.inertia.mass);
    if (e <= 0.0 || p.link < 0 || p.link >= arm.nq) continue;
    glPushMatrix();
    MultMatrix(X_WL[p.link]);
    DrawCube(p.inertia.com, e);
    glPopMatrix();
  }
}

void DrawPath(const std::vector<Vector3d>& path, const Color& c, float width) {
  if (path.size() < 2) return;
  glLineWidth(width);
  SetColor(c);
  glBegin(GL_LINE_STRIP);
  for (const Vector3d& p : path) glVertex3d(p.x(), p.y(), p.z());
  glEnd();
}

}  // namespace

bool RenderingAvailable() {
  static const bool available = [] {
    const std::lock_guard lock(RenderMutex());
    OSMesaContext ctx = CreateContext();
    if (ctx == nullptr) return false;
    std::vector<std::uint8_t> buf(4 * 4 * 4);
    const bool ok = OSMesaMakeCurrent(ctx, buf.data(), GL_UNSIGNED_BYTE, 4, 4) == GL_TRUE;
    OSMesaDestroyContext(ctx);
    return ok;
  }();
  return available;
}

Renderer::Renderer(int width, int height, int supersample)
    : width_(width), height_(height), supersample_(supersample) {
  if (width < 1 || width > 4096 || height < 1 || height > 4096) {
    throw std::invalid_argument("Renderer: image size must be within 1..4096 pixels, got " +
                                std::to_string(width) + "x" + std::to_string(height));
  }
  if (supersample < 1 || supersample > 4) {
    throw std::invalid_argument("Renderer: supersample must be within 1..4, got " +
                                std::to_string(supersample));
  }
  const std::lock_guard lock(RenderMutex());
  context_ = CreateContext();
  if (context_ == nullptr) throw std::runtime_error("OSMesa: cannot create an OpenGL context");
  buffer_.assign(4u * width * supersample * height * supersample, 0);
}

Renderer::~Renderer() {
  const std::lock_guard lock(RenderMutex());
  OSMesaDestroyContext(static_cast<OSMesaContext>(context_));
}

Image Renderer::Render(const ArmScene& scene, const FrameState& frame, const Camera& camera) {
  const sim::ArmModel& arm = scene.model();
  if (frame.q.size() != arm.nq) {
    throw std::invalid_argument("Renderer: q has " + std::to_string(frame.q.size()) +
                                " entries, the arm " + std::to_string(arm.nq) + " joints");
  }
  std::vector<Eigen::Isometry3d> X_WL;
  {
    sim::DynamicsData data(arm);
    sim::LinkPoses(arm, &data, frame.q, &X_WL);
  }
  const int W = width_ * supersample_, H = height_ * supersample_;
  const float s = static_cast<float>(supersample_);
  const Palette& pal = scene.palette;

  const std::lock_guard lock(RenderMutex());
  if (OSMesaMakeCurrent(static_cast<OSMesaContext>(context_), buffer_.data(), GL_UNSIGNED_BYTE, W,
                        H) != GL_TRUE) {
    throw std::runtime_error("OSMesa: cannot make the context current");
  }
  glViewport(0, 0, W, H);
  glClearStencil(0);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
  glShadeModel(GL_SMOOTH);
  glDisable(GL_CULL_FACE);

  // sky: a vertical gradient behind everything
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_LIGHTING);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glBegin(GL_QUADS);
  SetColor(pal.sky_horizon);
  glVertex2d(-1, -1);
  glVertex2d(1, -1);
  SetColor(pal.sky_top);
  glVertex2d(1, 1);
  glVertex2d(-1, 1);
  glEnd();

  // the camera
  const Eigen::Matrix4d P = ProjectionMatrix(camera, static_cast<double>(width_) / height_);
  const Eigen::Matrix4d V = ViewMatrix(camera);
  glMatrixMode(GL_PROJECTION);
  glLoadMatrixd(P.data());
  glMatrixMode(GL_MODELVIEW);
  glLoadMatrixd(V.data());
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);

  // floor: solid inside, fading into the horizon at the rim; marks the stencil for the shadow
  const double hw = scene.floor_half_width(), rim = 1.8 * hw;
  glEnable(GL_STENCIL_TEST);
  glStencilFunc(GL_ALWAYS, 1, 0xff);
  glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(1.0f, 1.0f);
  glBegin(GL_QUADS);
  SetColor(pal.floor);
  glVertex3d(-hw, -hw, 0);
  glVertex3d(hw, -hw, 0);
  glVertex3d(hw, hw, 0);
  glVertex3d(-hw, hw, 0);
  const double corners[5][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}, {-1, -1}};
  for (int k = 0; k < 4; ++k) {
    SetColor(pal.floor);
    glVertex3d(hw * corners[k][0], hw * corners[k][1], 0);
    glVertex3d(hw * corners[k + 1][0], hw * corners[k + 1][1], 0);
    SetColor(pal.floor, 0.0f);
    glVertex3d(rim * corners[k + 1][0], rim * corners[k + 1][1], 0);
    glVertex3d(rim * corners[k][0], rim * corners[k][1], 0);
  }
  glEnd();
  glDisable(GL_POLYGON_OFFSET_FILL);
  glDisable(GL_STENCIL_TEST);
  // the grid
  const double g = scene.grid_spacing();
  const int lines = static_cast<int>(std::floor(hw / g));
  glLineWidth(1.2f * s);
  SetColor(pal.grid);
  glBegin(GL_LINES);
  for (int i = -lines; i <= lines; ++i) {
    glVertex3d(i * g, -lines * g, 0);
    glVertex3d(i * g, lines * g, 0);
    glVertex3d(-lines * g, i * g, 0);
    glVertex3d(lines * g, i * g, 0);
  }
  glEnd();

  // the key light, also the shadow's direction (towards the light)
  const Vector3d key = Vector3d(0.35, -0.45, 1.0).normalized();
  const Vector3d fill = Vector3d(-0.7, 0.4, 0.35).normalized();

  // shadow: the arm flattened onto the floor along the key light, darkening each floor pixel once
  {
    Eigen::Matrix4d S = Eigen::Matrix4d::Identity();
    const double eps = 1e-4 * scene.size();
    S(0, 2) = -key.x() / key.z();
    S(1, 2) = -key.y() / key.z();
    S(0, 3) = eps * key.x() / key.z();
    S(1, 3) = eps * key.y() / key.z();
    S(2, 2) = 0.0;
    S(2, 3) = eps;
    glDisable(GL_DEPTH_TEST);
    glEnable(GL_STENCIL_TEST);
    glStencilFunc(GL_EQUAL, 1, 0xff);
    glStencilOp(GL_KEEP, GL_KEEP, GL_ZERO);
    glPushMatrix();
    glMultMatrixd(S.data());
    glColor4f(0.15f, 0.16f, 0.18f, 0.30f);
    DrawArm(scene, frame, X_WL, false);
    glPopMatrix();
    glDisable(GL_STENCIL_TEST);
    glEnable(GL_DEPTH_TEST);
  }

  // the arm, lit
  glDisable(GL_BLEND);
  glEnable(GL_LIGHTING);
  glEnable(GL_NORMALIZE);
  glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, GL_TRUE);
  const GLfloat ambient[] = {0.28f, 0.28f, 0.30f, 1.0f};
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
  const GLfloat key_pos[] = {static_cast<GLfloat>(key.x()), static_cast<GLfloat>(key.y()),
                             static_cast<GLfloat>(key.z()), 0.0f};
  const GLfloat key_diffuse[] = {0.80f, 0.79f, 0.76f, 1.0f};
  const GLfloat key_specular[] = {0.45f, 0.45f, 0.45f, 1.0f};
  const GLfloat fill_pos[] = {static_cast<GLfloat>(fill.x()), static_cast<GLfloat>(fill.y()),
                              static_cast<GLfloat>(fill.z()), 0.0f};
  const GLfloat fill_diffuse[] = {0.30f, 0.32f, 0.38f, 1.0f};
  const GLfloat black[] = {0.0f, 0.0f, 0.0f, 1.0f};
  const GLfloat no_ambient[] = {0.0f, 0.0f, 0.0f, 1.0f};
  glEnable(GL_LIGHT0);
  glLightfv(GL_LIGHT0, GL_POSITION, key_pos);  // transformed by the view matrix: world frame
  glLightfv(GL_LIGHT0, GL_AMBIENT, no_ambient);
  glLightfv(GL_LIGHT0, GL_DIFFUSE, key_diffuse);
  glLightfv(GL_LIGHT0, GL_SPECULAR, key_specular);
  glEnable(GL_LIGHT1);
  glLightfv(GL_LIGHT1, GL_POSITION, fill_pos);
  glLightfv(GL_LIGHT1, GL_AMBIENT, no_ambient);
  glLightfv(GL_LIGHT1, GL_DIFFUSE, fill_diffuse);
  glLightfv(GL_LIGHT1, GL_SPECULAR, black);
  glEnable(GL_COLOR_MATERIAL);
  glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
  const GLfloat specular[] = {0.35f, 0.35f, 0.35f, 1.0f};
  glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, specular);
  glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, 48.0f);
  DrawArm(scene, frame, X_WL, true);
  glDisable(GL_LIGHTING);

  // trails: the desired path, then the path travelled
  glEnable(GL_BLEND);
  DrawPath(frame.desired_path, pal.desired_path, 2.0f * s);
  DrawPath(frame.actual_path, pal.actual_path, 2.5f * s);
  glFinish();

  // box-filter the supersampled frame down; OSMesa's rows are bottom-up
  Image out(width_, height_);
  const int n = supersample_ * supersample_;
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      unsigned sum[3] = {0, 0, 0};
      for (int dy = 0; dy < supersample_; ++dy) {
        const int row = H - 1 - (y * supersample_ + dy);
        const std::uint8_t* p =
            &buffer_[4u * (static_cast<std::size_t>(row) * W + x * supersample_)];
        for (int dx = 0; dx < supersample_; ++dx, p += 4) {
          sum[0] += p[0];
          sum[1] += p[1];
          sum[2] += p[2];
        }
      }
      std::uint8_t* o = out.at(x, y);
      for (int c = 0; c < 3; ++c) o[c] = static_cast<std::uint8_t>((sum[c] + n / 2) / n);
    }
  }
  return out;
}

}  // namespace adb::render
