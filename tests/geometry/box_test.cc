#include "hmpc/geometry/box.h"

#include <array>
#include <cstddef>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace hmpc::geometry {
namespace {

// A box with distinct extents on every axis, so a mixed-up axis shows.
const Box kBox{Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(4, 6, 8)};

bool Holds(const FaceHalfSpace& face, const Eigen::Vector3d& p_W) {
  return face.g.dot(p_W) <= face.h;
}

// Face f = 2a + s: axis a, s = 0 the low side (g = e_a, h = min_a), s = 1 the
// high side (g = −e_a, h = −max_a).
TEST(BoxFacesTest, KnownAnswersInTheDocumentedOrder) {
  const std::array<FaceHalfSpace, 6> faces = BoxFaces(kBox);
  for (int axis = 0; axis < 3; ++axis) {
    const auto low = static_cast<std::size_t>(2 * axis);
    EXPECT_EQ(faces[low].g, Eigen::Vector3d::Unit(axis)) << "face " << low;
    EXPECT_EQ(faces[low].h, kBox.min_W[axis]) << "face " << low;
    EXPECT_EQ(faces[low + 1].g, -Eigen::Vector3d::Unit(axis)) << "face " << low + 1;
    EXPECT_EQ(faces[low + 1].h, -kBox.max_W[axis]) << "face " << low + 1;
  }
}

// For each face: a point beyond it and a point exactly on it (the face's
// center, exact in binary) satisfy it; the box's center and a point just
// inside the face satisfy no face at all.
TEST(BoxFacesTest, FaceHoldsBeyondAndOnItAndNoFaceHoldsInside) {
  const std::array<FaceHalfSpace, 6> faces = BoxFaces(kBox);
  const Eigen::Vector3d center = kBox.center();  // (2.5, 4, 5.5)
  for (std::size_t f = 0; f < faces.size(); ++f) {
    SCOPED_TRACE(testing::Message() << "face " << f);
    const int axis = static_cast<int>(f / 2);
    const bool high = f % 2 == 1;
    Eigen::Vector3d on_face = center;
    on_face[axis] = high ? kBox.max_W[axis] : kBox.min_W[axis];
    Eigen::Vector3d beyond = on_face;
    beyond[axis] += high ? 0.5 : -0.5;
    Eigen::Vector3d just_inside = on_face;
    just_inside[axis] += high ? -1e-9 : 1e-9;
    EXPECT_TRUE(Holds(faces[f], on_face));
    EXPECT_TRUE(Holds(faces[f], beyond));
    EXPECT_FALSE(Holds(faces[f], just_inside));
    ASSERT_TRUE(kBox.ContainsStrictly(just_inside));
    EXPECT_TRUE(kBox.Contains(on_face));  // closed: the face belongs to the box
    EXPECT_FALSE(kBox.ContainsStrictly(on_face));
    EXPECT_FALSE(kBox.Contains(beyond));
    for (const FaceHalfSpace& face : faces) EXPECT_FALSE(Holds(face, just_inside));
  }
  for (const FaceHalfSpace& face : faces) EXPECT_FALSE(Holds(face, center));
}

// A point is outside the open box iff some face holds: checked on a grid that
// includes the boundary planes (1, 4 on x; 2, 6 on y; 3, 8 on z).
TEST(BoxFacesTest, SomeFaceHoldsIffOutsideTheOpenBox) {
  const std::array<FaceHalfSpace, 6> faces = BoxFaces(kBox);
  int num_inside = 0;
  for (int i = 0; i <= 10; ++i) {
    for (int j = 0; j <= 12; ++j) {
      for (int k = 0; k <= 14; ++k) {
        const Eigen::Vector3d p(0.5 * i, 1.0 + 0.5 * j, 2.0 + 0.5 * k);  // exact in binary
        bool some_face = false;
        for (const FaceHalfSpace& face : faces) some_face = some_face || Holds(face, p);
        EXPECT_EQ(some_face, !kBox.ContainsStrictly(p)) << p.transpose();
        if (!some_face) ++num_inside;
      }
    }
  }
  // Interior grid points: x in 1.5..3.5 (5), y in 2.5..5.5 (7), z in 3.5..7.5 (9).
  EXPECT_EQ(num_inside, 5 * 7 * 9);
}

}  // namespace
}  // namespace hmpc::geometry
