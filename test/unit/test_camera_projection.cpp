// Camera projection, overlay drawing and the image-mask filter logic, against hand computations.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "lidar_tracking/ros/camera_projection.h"
#include "lidar_tracking/ros/image_mask_filter.h"

using namespace lidar_tracking;

namespace
{
CameraModel vga()
{
  CameraModel m;
  m.setPinhole(640, 480, 500, 500, 320, 240);
  return m;
}

PointXYZIRL point(float x, float y, float z)
{
  PointXYZIRL p;
  p.x = x, p.y = y, p.z = z;
  p.intensity = 0, p.label = 0, p.ring = 0;
  return p;
}

// Lidar frame (x forward, y left, z up) -> optical camera frame (z forward, x right, y down).
Eigen::Isometry3d cameraFromLidar()
{
  Eigen::Matrix3d r;
  r << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  return t;
}
}  // namespace

TEST(CameraProjection, PinholePointLandsOnItsPixel)
{
  cv::Point2d px;
  ASSERT_TRUE(vga().project(Eigen::Vector3d(1.0, 0.5, 10.0), 0.1, px));
  EXPECT_NEAR(px.x, 370.0, 1e-9);  // 500 * 0.1 + 320
  EXPECT_NEAR(px.y, 265.0, 1e-9);  // 500 * 0.05 + 240
}

TEST(CameraProjection, PlumbBobDistortionMatchesHandComputation)
{
  CameraModel m = vga();
  m.setDistortion({ -0.2, 0.05, 0.001, -0.002, 0.0 });
  cv::Point2d px;
  ASSERT_TRUE(m.project(Eigen::Vector3d(2.0, 1.0, 10.0), 0.1, px));
  // x = 0.2, y = 0.1, r2 = 0.05, radial = 1 - 0.2 r2 + 0.05 r2^2 = 0.990125
  // x' = x radial + 2 p1 x y + p2 (r2 + 2 x^2) = 0.197805
  // y' = y radial + p1 (r2 + 2 y^2) + 2 p2 x y = 0.0990025
  EXPECT_NEAR(px.x, 500 * 0.197805 + 320, 1e-6);
  EXPECT_NEAR(px.y, 500 * 0.0990025 + 240, 1e-6);
}

TEST(CameraProjection, CameraInfoGivesTheSameModel)
{
  sensor_msgs::CameraInfo info;
  info.width = 640;
  info.height = 480;
  info.K = { 500, 0, 320, 0, 500, 240, 0, 0, 1 };
  info.distortion_model = "plumb_bob";
  info.D = { -0.2, 0.05, 0.001, -0.002, 0.0 };
  CameraModel m;
  std::string error;
  ASSERT_TRUE(m.fromCameraInfo(info, &error)) << error;
  cv::Point2d px;
  ASSERT_TRUE(m.project(Eigen::Vector3d(2.0, 1.0, 10.0), 0.1, px));
  EXPECT_NEAR(px.x, 500 * 0.197805 + 320, 1e-6);

  sensor_msgs::CameraInfo bad = info;
  bad.width = 0;
  EXPECT_FALSE(m.fromCameraInfo(bad, &error));
  bad = info;
  bad.K = { 0, 0, 0, 0, 0, 0, 0, 0, 0 };
  EXPECT_FALSE(m.fromCameraInfo(bad, &error));
  bad = info;
  bad.distortion_model = "equidistant";
  EXPECT_FALSE(m.fromCameraInfo(bad, &error));
  EXPECT_NE(error.find("equidistant"), std::string::npos);
  bad = info;
  bad.D = { 0.1, 0.2, 0.3 };
  EXPECT_FALSE(m.fromCameraInfo(bad, &error));
}

TEST(CameraProjection, BehindAndOutsideAreCulled)
{
  const CameraModel m = vga();
  cv::Point2d px;
  EXPECT_FALSE(m.project(Eigen::Vector3d(0, 0, -5), 0.1, px));    // behind
  EXPECT_FALSE(m.project(Eigen::Vector3d(0, 0, 0.05), 0.1, px));  // closer than min_depth
  EXPECT_FALSE(m.project(Eigen::Vector3d(10, 0, 1), 0.1, px));    // far right of the image
  EXPECT_FALSE(m.project(Eigen::Vector3d(0, 0.49, 1), 0.1, px));  // v = 485 > 479.5
  EXPECT_TRUE(m.project(Eigen::Vector3d(0, 0.47, 1), 0.1, px));   // v = 475
}

TEST(CameraProjection, StrongDistortionDoesNotFoldFarPointsIntoTheImage)
{
  CameraModel m = vga();
  m.setDistortion({ -0.3, 0, 0, 0, 0 });
  // x = 2: the polynomial gives x' = 2 (1 - 0.3 * 4) = -0.4, i.e. u = 120 inside the image,
  // although the point is 63 degrees off axis, far outside the field of view.
  cv::Point2d px;
  EXPECT_FALSE(m.project(Eigen::Vector3d(2, 0, 1), 0.1, px));
  EXPECT_TRUE(m.project(Eigen::Vector3d(0.3, 0, 1), 0.1, px));
  EXPECT_TRUE(m.project(Eigen::Vector3d(1.0, 0, 1), 0.1, px, false));   // still where r(1 - 0.3 r^2) grows
  EXPECT_FALSE(m.project(Eigen::Vector3d(1.1, 0, 1), 0.1, px, false));  // past its maximum at r = 1.054
}

TEST(CameraProjection, CloudInTheLidarFrame)
{
  Cloud cloud;
  cloud.push_back(point(10, -1, -0.5));  // 10 m ahead, 1 m right, 0.5 m down -> camera (1, 0.5, 10)
  cloud.push_back(point(-10, 0, 0));     // behind
  cloud.push_back(point(1, 10, 0));      // far left, outside the image
  const auto projected = projectCloud(vga(), cameraFromLidar(), cloud, 0.1);
  ASSERT_EQ(projected.size(), 1u);
  EXPECT_EQ(projected[0].index, 0u);
  EXPECT_NEAR(projected[0].pixel.x, 370.0, 1e-6);
  EXPECT_NEAR(projected[0].pixel.y, 265.0, 1e-6);
  EXPECT_NEAR(projected[0].depth, 10.0, 1e-5);
}

TEST(CameraOverlay, DepthColourRamp)
{
  EXPECT_EQ(depthColour(1, 1, 61), cv::Vec3b(0, 0, 255));    // near: red (BGR)
  EXPECT_EQ(depthColour(31, 1, 61), cv::Vec3b(0, 255, 0));   // middle: green
  EXPECT_EQ(depthColour(61, 1, 61), cv::Vec3b(255, 0, 0));   // far: blue
  EXPECT_EQ(depthColour(500, 1, 61), cv::Vec3b(255, 0, 0));  // beyond far: clamped
}

TEST(CameraOverlay, PointIsDrawnInItsDepthColourOnItsPixel)
{
  cv::Mat bgr(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
  Cloud cloud;
  cloud.push_back(point(10, -1, -0.5));  // lands on (370, 265) at depth 10
  drawPoints(bgr, projectCloud(vga(), cameraFromLidar(), cloud, 0.1), 1.0, 61.0, 1);
  const cv::Vec3b expected = depthColour(10.0, 1.0, 61.0);
  EXPECT_EQ(bgr.at<cv::Vec3b>(265, 370), expected);
  EXPECT_EQ(bgr.at<cv::Vec3b>(265, 371), expected);   // radius 1
  EXPECT_EQ(bgr.at<cv::Vec3b>(265, 373), cv::Vec3b(0, 0, 0));
  int drawn = 0;
  for (auto it = bgr.begin<cv::Vec3b>(); it != bgr.end<cv::Vec3b>(); ++it)
    drawn += *it != cv::Vec3b(0, 0, 0);
  EXPECT_EQ(drawn, 5);  // a radius-1 disc is 5 pixels
}

TEST(CameraOverlay, NearPointsAreDrawnOverFarOnes)
{
  cv::Mat bgr(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
  std::vector<ProjectedPoint> pts(2);
  pts[0].pixel = cv::Point2d(100, 100), pts[0].depth = 5.f;
  pts[1].pixel = cv::Point2d(100, 100), pts[1].depth = 50.f;
  drawPoints(bgr, pts, 1.0, 61.0, 0);
  EXPECT_EQ(bgr.at<cv::Vec3b>(100, 100), depthColour(5.0, 1.0, 61.0));
}

TEST(CameraOverlay, BoxRectangleAndCulling)
{
  const CameraModel m = vga();
  OverlayBox box;
  box.camera_from_box.translation() = Eigen::Vector3d(0, 0, 10);
  box.size = Eigen::Vector3d(2, 2, 2);
  cv::Rect2d r;
  ASSERT_TRUE(boxImageRect(m, box, 0.1, r));
  EXPECT_NEAR(r.x, 320 - 500.0 / 9.0, 1e-6);  // near face at z = 9, x = -1
  EXPECT_NEAR(r.y, 240 - 500.0 / 9.0, 1e-6);
  EXPECT_NEAR(r.width, 1000.0 / 9.0, 1e-6);

  OverlayBox behind = box;
  behind.camera_from_box.translation() = Eigen::Vector3d(0, 0, -10);
  EXPECT_FALSE(boxImageRect(m, behind, 0.1, r));
  EXPECT_TRUE(projectBoxEdges(m, behind, 0.1).empty());

  // A box around the camera: only its front part is drawn, clipped to the image.
  OverlayBox around = box;
  around.camera_from_box.translation() = Eigen::Vector3d(0, 0, 1);
  around.size = Eigen::Vector3d(4, 4, 4);
  ASSERT_TRUE(boxImageRect(m, around, 0.1, r));
  EXPECT_NEAR(r.x, -0.5, 1e-9);
  EXPECT_NEAR(r.br().x, 639.5, 1e-9);

  cv::Mat bgr(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
  box.id = 3;
  box.speed = 4.2;
  ASSERT_TRUE(drawBox(bgr, m, box, 0.1));
  // The near face's bottom edge runs along v = 240 + 500/9 = 295.6 between u = 264 and 376.
  const cv::Vec3b& on_edge = bgr.at<cv::Vec3b>(296, 320);
  EXPECT_GT(on_edge[0] + on_edge[1] + on_edge[2], 0);
  EXPECT_EQ(bgr.at<cv::Vec3b>(240, 320), cv::Vec3b(0, 0, 0));  // inside the box: untouched

  // The caption is left out for boxes smaller than caption_min_height (this one is 111 px tall).
  auto drawnPixels = [](const cv::Mat& m) {
    int n = 0;
    for (auto it = m.begin<cv::Vec3b>(); it != m.end<cv::Vec3b>(); ++it)
      n += *it != cv::Vec3b(0, 0, 0);
    return n;
  };
  cv::Mat with_caption(480, 640, CV_8UC3, cv::Scalar(0, 0, 0)), without(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
  ASSERT_TRUE(drawBox(with_caption, m, box, 0.1, 100.0));
  ASSERT_TRUE(drawBox(without, m, box, 0.1, 120.0));
  EXPECT_GT(drawnPixels(with_caption), drawnPixels(without) + 50);
  EXPECT_EQ(drawnPixels(with_caption), drawnPixels(bgr));
}

TEST(MaskFilter, InstanceMaskDilation)
{
  cv::Mat ids = cv::Mat::zeros(50, 100, CV_16UC1);
  ids(cv::Rect(40, 20, 10, 10)).setTo(7);  // x 40..49, y 20..29
  const cv::Mat keep = keepMaskFromInstances(ids, 2);
  ASSERT_EQ(keep.type(), CV_8UC1);
  EXPECT_TRUE(keep.at<uchar>(20, 38));
  EXPECT_FALSE(keep.at<uchar>(20, 37));
  EXPECT_TRUE(keep.at<uchar>(29, 51));
  EXPECT_FALSE(keep.at<uchar>(29, 52));
  EXPECT_TRUE(keep.at<uchar>(18, 45));   // two rows above
  EXPECT_FALSE(keep.at<uchar>(17, 45));  // three rows above
  EXPECT_EQ(cv::countNonZero(keep), 14 * 14);
  EXPECT_EQ(cv::countNonZero(keepMaskFromInstances(ids, 0)), 100);
}

TEST(MaskFilter, BoxesCoverThePixelsWhoseCentreIsInside)
{
  const cv::Mat keep = keepMaskFromBoxes(100, 50, { cv::Rect2d(39.5, 19.5, 10, 10) }, 2);
  EXPECT_EQ(cv::countNonZero(keep), 14 * 14);
  EXPECT_TRUE(keep.at<uchar>(20, 38));
  EXPECT_FALSE(keep.at<uchar>(20, 37));
  // Boxes reaching over the border are clipped, empty ones ignored.
  const cv::Mat edge = keepMaskFromBoxes(100, 50, { cv::Rect2d(-20, -20, 25, 25), cv::Rect2d(10, 10, 0, 5) }, 0);
  EXPECT_EQ(cv::countNonZero(edge), 5 * 5);
}

TEST(MaskFilter, KeepsMaskedPointsAndOptionallyTheUnobserved)
{
  CameraKeepMask cam;
  cam.model.setPinhole(100, 50, 50, 50, 49.5, 24.5);
  cv::Mat ids = cv::Mat::zeros(50, 100, CV_16UC1);
  ids(cv::Rect(40, 20, 10, 10)).setTo(3);
  cam.keep = keepMaskFromInstances(ids, 2);
  cam.camera_from_cloud = Eigen::Isometry3d::Identity();  // the cloud is in the camera frame
  // u = 49.5 + 5 x and v = 24.5 + 5 y at z = 10
  Cloud in;
  in.push_back(point(-0.9, 0.1, 10));  // pixel (45, 25): on the instance
  in.push_back(point(-2.5, 0.1, 10));  // pixel (37, 25): 3 px off the instance, outside the dilation
  in.push_back(point(-2.3, 0.1, 10));  // pixel (38, 25): 2 px off, kept by the dilation
  in.push_back(point(0, 0, -10));      // behind: no camera sees it
  Cloud out;
  MaskFilterStats stats;
  filterByMasks(in, { cam }, false, 0.1, out, &stats);
  EXPECT_EQ(stats.points_in, 4u);
  EXPECT_EQ(stats.observed, 3u);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_FLOAT_EQ(out.points[0].x, -0.9f);
  EXPECT_FLOAT_EQ(out.points[1].x, -2.3f);
  filterByMasks(in, { cam }, true, 0.1, out, &stats);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_FLOAT_EQ(out.points[2].z, -10.f);
  // Without dilation the point 2 px off goes too.
  cam.keep = keepMaskFromInstances(ids, 0);
  filterByMasks(in, { cam }, false, 0.1, out, &stats);
  EXPECT_EQ(out.size(), 1u);
  // No camera at all: everything is unobserved.
  filterByMasks(in, {}, false, 0.1, out, &stats);
  EXPECT_EQ(out.size(), 0u);
}

TEST(MaskFilter, NearestStampWithinTolerance)
{
  const std::vector<double> stamps{ 1.0, 1.1, 1.2 };
  EXPECT_EQ(nearestStamp(stamps, 1.13, 0.05), 1);
  EXPECT_EQ(nearestStamp(stamps, 1.5, 0.05), -1);
  EXPECT_EQ(nearestStamp({ 1.0, 1.5 }, 1.25, 0.25), 0);  // tie (exact in binary): the earlier one
  EXPECT_EQ(nearestStamp({}, 1.0, 1.0), -1);
}
