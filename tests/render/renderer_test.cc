// The offscreen renderer: image size, the arm where forward kinematics puts it, row order, PNG.

#include "render/renderer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "common/json_io.h"
#include "fixture.h"
#include "render/image.h"
#include "render/scene.h"
#include "sim/dynamics.h"

namespace adb::render {
namespace {

using Eigen::Vector3d;

struct Rgb {
  int r, g, b;
};

Rgb PixelAt(const Image& image, double x, double y) {
  const int xi = static_cast<int>(x), yi = static_cast<int>(y);
  EXPECT_TRUE(xi >= 0 && xi < image.width && yi >= 0 && yi < image.height) << x << ", " << y;
  const std::uint8_t* p =
      image.at(std::clamp(xi, 0, image.width - 1), std::clamp(yi, 0, image.height - 1));
  return {p[0], p[1], p[2]};
}

// the link colour, shaded: clearly orange (red well above green well above blue)
bool IsLinkColour(const Rgb& c) { return c.r > 110 && c.r > c.g + 50 && c.g > c.b + 20; }
// the payload colour, shaded: green dominates
bool IsPayloadColour(const Rgb& c) { return c.g > c.r + 30 && c.g > c.b + 20; }
// sky, floor and grid: nearly grey or pale blue, never saturated
bool IsBackground(const Rgb& c) { return std::abs(c.r - c.g) < 25 && c.b >= c.r - 10 && c.r > 120; }

std::string Describe(const Rgb& c) {
  return "(" + std::to_string(c.r) + ", " + std::to_string(c.g) + ", " + std::to_string(c.b) + ")";
}

class RendererTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!RenderingAvailable()) GTEST_SKIP() << "no OSMesa context";
  }
};

TEST_F(RendererTest, ImageHasTheRequestedSize) {
  const ArmScene scene(test::MakeThreeLinkArm());
  Renderer renderer(123, 77, 2);
  FrameState frame;
  frame.q = Eigen::VectorXd::Zero(3);
  const Image image = renderer.Render(scene, frame, scene.DefaultCamera());
  EXPECT_EQ(image.width, 123);
  EXPECT_EQ(image.height, 77);
  EXPECT_EQ(image.rgb.size(), 3u * 123 * 77);
}

TEST_F(RendererTest, RejectsBadSizesAndJointCounts) {
  EXPECT_THROW(Renderer(0, 10), std::invalid_argument);
  EXPECT_THROW(Renderer(10, 10, 5), std::invalid_argument);
  const ArmScene scene(test::MakeThreeLinkArm());
  Renderer renderer(32, 32, 1);
  FrameState frame;
  frame.q = Eigen::VectorXd::Zero(2);
  EXPECT_THROW(renderer.Render(scene, frame, scene.DefaultCamera()), std::invalid_argument);
}

// the middle of every link capsule, projected through the camera, shows the link colour; a point
// of the floor far from the arm and the sky above show background
void CheckArmWhereKinematicsPutsIt(const sim::ArmModel& arm, const Eigen::VectorXd& q) {
  const ArmScene scene(arm);
  const Camera camera = scene.DefaultCamera();
  Renderer renderer(320, 240, 2);
  FrameState frame;
  frame.q = q;
  const Image image = renderer.Render(scene, frame, camera);
  sim::DynamicsData data(arm);
  std::vector<Eigen::Isometry3d> X_WL;
  sim::LinkPoses(arm, &data, q, &X_WL);
  int checked = 0;
  for (const Segment& s : scene.segments()) {
    // long enough to show orange between the joint rings, and not hidden behind another part
    if ((s.b - s.a).norm() < 3.5 * scene.link_radius()) continue;
    const Eigen::Isometry3d X = s.link < 0 ? Eigen::Isometry3d::Identity() : X_WL[s.link];
    const Vector3d mid = X * (0.5 * (s.a + s.b));
    const Vector3d px = ProjectToPixel(camera, image.width, image.height, mid);
    const Rgb c = PixelAt(image, px.x(), px.y());
    EXPECT_TRUE(IsLinkColour(c)) << arm.name << " segment of link " << s.link << " at pixel ("
                                 << px.x() << ", " << px.y() << ") is " << Describe(c);
    ++checked;
  }
  EXPECT_GE(checked, 3);
  // the floor at a far corner, on the side away from the arm's shadow
  const Vector3d floor = Vector3d(-0.9, 0.9, 0.0) * scene.floor_half_width();
  const Vector3d pf = ProjectToPixel(camera, image.width, image.height, floor);
  if (pf.x() >= 0 && pf.x() < image.width && pf.y() >= 0 && pf.y() < image.height) {
    EXPECT_TRUE(IsBackground(PixelAt(image, pf.x(), pf.y())))
        << Describe(PixelAt(image, pf.x(), pf.y()));
  }
  EXPECT_TRUE(IsBackground(PixelAt(image, 2, 2))) << Describe(PixelAt(image, 2, 2));
}

TEST_F(RendererTest, ArmPixelsSitWhereForwardKinematicsPutsThem) {
  Eigen::VectorXd q3(3);
  q3 << -0.5, 0.6, -0.4;
  CheckArmWhereKinematicsPutsIt(test::MakeThreeLinkArm(), q3);
  Eigen::VectorXd q7(7);
  q7 << 0.3, 0.9, 0.0, -0.9, 0.0, 0.6, 0.0;
  CheckArmWhereKinematicsPutsIt(test::MakeSevenDofArm(), q7);
}

TEST_F(RendererTest, MovingAJointMovesTheLinkPixels) {
  // the same point of the forearm in two poses: orange where the kinematics says, only there
  const sim::ArmModel arm = test::MakeThreeLinkArm();
  const ArmScene scene(arm);
  const Camera camera = scene.DefaultCamera();
  Renderer renderer(320, 240, 1);
  sim::DynamicsData data(arm);
  Eigen::VectorXd qa(3), qb(3);
  qa << 0.0, 0.9, 0.0;
  qb << 0.0, -0.9, 0.0;
  std::vector<Eigen::Isometry3d> Xa, Xb;
  sim::LinkPoses(arm, &data, qa, &Xa);
  sim::LinkPoses(arm, &data, qb, &Xb);
  const Vector3d local(0.3, 0.0, 0.0);  // on link 2, which the elbow swings
  const Vector3d pa = ProjectToPixel(camera, 320, 240, Xa[1] * local);
  const Vector3d pb = ProjectToPixel(camera, 320, 240, Xb[1] * local);
  ASSERT_GT((pa - pb).head<2>().norm(), 20.0);
  FrameState frame;
  frame.q = qa;
  const Image a = renderer.Render(scene, frame, camera);
  frame.q = qb;
  const Image b = renderer.Render(scene, frame, camera);
  EXPECT_TRUE(IsLinkColour(PixelAt(a, pa.x(), pa.y()))) << Describe(PixelAt(a, pa.x(), pa.y()));
  EXPECT_TRUE(IsLinkColour(PixelAt(b, pb.x(), pb.y()))) << Describe(PixelAt(b, pb.x(), pb.y()));
  EXPECT_FALSE(IsLinkColour(PixelAt(a, pb.x(), pb.y()))) << Describe(PixelAt(a, pb.x(), pb.y()));
  EXPECT_FALSE(IsLinkColour(PixelAt(b, pa.x(), pa.y()))) << Describe(PixelAt(b, pa.x(), pa.y()));
}

TEST_F(RendererTest, RowsAreTopDown) {
  // the arm pointing straight up: its tip is in the upper half of the PNG, the floor under the
  // base in the lower half, and the top row is sky
  const sim::ArmModel arm = test::MakeThreeLinkArm();
  const ArmScene scene(arm);
  const Camera camera = scene.DefaultCamera();
  Renderer renderer(240, 240, 1);
  FrameState frame;
  frame.q = Eigen::Vector3d(-1.5707963, 0.0, 0.0);  // pitch up
  const Image image = renderer.Render(scene, frame, camera);
  sim::DynamicsData data(arm);
  const Vector3d tip = sim::EndEffectorPose(arm, &data, frame.q).translation();
  ASSERT_GT(tip.z(), 1.0);
  std::vector<Eigen::Isometry3d> X_WL;
  sim::LinkPoses(arm, &data, frame.q, &X_WL);
  const Vector3d high = X_WL[2] * Vector3d(0.15, 0.0, 0.0);  // the hand, high above the floor
  const Vector3d ph = ProjectToPixel(camera, 240, 240, high);
  ASSERT_LT(ph.y(), 100.0) << "the test needs the hand in the upper part of the image";
  EXPECT_TRUE(IsLinkColour(PixelAt(image, ph.x(), ph.y())))
      << Describe(PixelAt(image, ph.x(), ph.y()));
  // flipped, the hand would appear at the mirrored row
  EXPECT_FALSE(IsLinkColour(PixelAt(image, ph.x(), 239 - ph.y())));
  // the sky's gradient: the top row is bluer than the horizon
  const Rgb top = PixelAt(image, 120, 0);
  EXPECT_GT(top.b - top.r, 10) << Describe(top);
}

TEST_F(RendererTest, PayloadIsDrawnAtItsCentreOfMass) {
  const sim::ArmModel arm = test::MakeThreeLinkArm();
  const ArmScene scene(arm);
  const Camera camera = scene.DefaultCamera();
  Renderer renderer(320, 240, 2);
  FrameState frame;
  frame.q = Eigen::Vector3d(-0.3, 0.5, -0.3);
  sim::Payload p;
  p.link = 2;
  p.inertia.mass = 2.0;
  p.inertia.com = Vector3d(0.3, 0.0, 0.0);
  frame.payloads = {p};
  const Image image = renderer.Render(scene, frame, camera);
  sim::DynamicsData data(arm);
  std::vector<Eigen::Isometry3d> X_WL;
  sim::LinkPoses(arm, &data, frame.q, &X_WL);
  // the point of the cube nearest the camera
  const Vector3d c = X_WL[2] * p.inertia.com;
  const Vector3d towards = (camera.eye - c).normalized() * 0.45 * PayloadCubeEdge(2.0);
  const Vector3d px = ProjectToPixel(camera, 320, 240, c + towards);
  EXPECT_TRUE(IsPayloadColour(PixelAt(image, px.x(), px.y())))
      << Describe(PixelAt(image, px.x(), px.y()));
  EXPECT_NEAR(PayloadCubeEdge(1.0), 0.1, 1e-12);
  EXPECT_EQ(PayloadCubeEdge(0.0), 0.0);
}

TEST_F(RendererTest, TrailsAreDrawn) {
  const sim::ArmModel arm = test::MakeThreeLinkArm();
  const ArmScene scene(arm);
  const Camera camera = scene.DefaultCamera();
  Renderer renderer(320, 240, 2);
  FrameState frame;
  frame.q = Eigen::Vector3d(-1.5707963, 0.0, 0.0);
  // a horizontal circle on the floor side away from the arm, drawn as the desired path
  for (int i = 0; i <= 64; ++i) {
    const double a = 2.0 * 3.141592653589793 * i / 64;
    frame.desired_path.push_back(Vector3d(0.6 + 0.3 * std::cos(a), -0.6 + 0.3 * std::sin(a), 0.5));
  }
  const Image image = renderer.Render(scene, frame, camera);
  const Vector3d px = ProjectToPixel(camera, 320, 240, frame.desired_path[16]);
  // somewhere within a pixel of the projected point, the path's blue
  bool blue = false;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const Rgb c = PixelAt(image, px.x() + dx, px.y() + dy);
      blue |= c.b > c.r + 60 && c.b > c.g + 30;
    }
  }
  EXPECT_TRUE(blue);
}

TEST_F(RendererTest, PngRoundTrip) {
  const ArmScene scene(test::MakeSevenDofArm());
  Renderer renderer(97, 61, 1);
  FrameState frame;
  frame.q = Eigen::VectorXd::Zero(7);
  const Image image = renderer.Render(scene, frame, scene.DefaultCamera());
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "adb_renderer_test";
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / "round_trip.png";
  WritePng(file, image);
  const Image back = ReadPng(file);
  EXPECT_EQ(back.width, image.width);
  EXPECT_EQ(back.height, image.height);
  EXPECT_EQ(back.rgb, image.rgb);
  // not a PNG: a clear error
  WriteFileAtomic(dir / "not.png", "hello");
  EXPECT_THROW(ReadPng(dir / "not.png"), std::runtime_error);
  EXPECT_THROW(ReadPng(dir / "missing.png"), std::runtime_error);
  std::filesystem::remove_all(dir);
}

TEST(ImageTest, FilmstripLaysFramesSideBySide) {
  Image a(40, 20, 10), b(20, 20, 200);
  const Image strip = Filmstrip({a, b}, 10, 2, 255);
  EXPECT_EQ(strip.height, 14);
  EXPECT_EQ(strip.width, 2 + 20 + 2 + 10 + 2);
  EXPECT_EQ(strip.at(0, 0)[0], 255);
  EXPECT_EQ(strip.at(5, 5)[0], 10);
  EXPECT_EQ(strip.at(2 + 20 + 2 + 3, 5)[1], 200);
  EXPECT_EQ(strip.at(2 + 20 + 1, 5)[2], 255);
}

}  // namespace
}  // namespace adb::render
