// The body description: YAML reading with errors that name the field, and statically consistent
// normal loads (they carry m g with no moment about the centre of mass).
#include "point_push/mechanics/body.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

using namespace point_push;

namespace {

const std::string kBox = std::string(POINT_PUSH_SOURCE_DIR) + "/config/box.yaml";

// Expects a BodyError whose message contains `needle` (the field it must name).
void expectError(const std::string& yaml, const std::string& needle) {
  try {
    Body::fromYamlString(yaml, "test.yaml");
    ADD_FAILURE() << "no error for:\n" << yaml;
  } catch (const BodyError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("test.yaml"), std::string::npos) << e.what();
  }
}

const std::string kHead =
    "mass: 2.0\ninertia: 0.03\nfootprint: [0.3, 0.3]\ncontact: [-0.15, 0.0]\n";
const std::string kSupports =
    "supports:\n  - {x: 0.15, y: 0.15, mu: 0.3}\n  - {x: -0.15, y: 0.15, mu: 0.3}\n"
    "  - {x: -0.15, y: -0.15, mu: 0.3}\n  - {x: 0.15, y: -0.15, mu: 0.3}\n";

// Sum of loads and their moment about the centre of mass.
void expectBalanced(const Body& b) {
  double sum = 0.0;
  Eigen::Vector2d moment = Eigen::Vector2d::Zero();
  for (const auto& s : b.supports()) {
    EXPECT_GE(s.normal_force, 0.0);
    sum += s.normal_force;
    moment += s.normal_force * s.position;
  }
  EXPECT_NEAR(sum, b.mass() * kGravity, 1e-9);  // 1e-9 N: rounding of a 3x3 solve
  EXPECT_NEAR(moment.norm(), 0.0, 1e-9);
}

}  // namespace

TEST(Body, ReadsTheDefaultBoxOfTable22) {
  const Body b = Body::fromYamlFile(kBox);
  EXPECT_DOUBLE_EQ(b.mass(), 2.0);
  EXPECT_DOUBLE_EQ(b.inertia(), 0.03);
  EXPECT_EQ(b.supports().size(), 4u);
  for (const auto& s : b.supports()) {
    EXPECT_NEAR(s.normal_force, 2.0 * kGravity / 4, 1e-12);  // symmetric layout: equal shares
    EXPECT_DOUBLE_EQ(s.mu, 0.3);
  }
  EXPECT_EQ(b.contact(), Eigen::Vector2d(-0.15, 0.0));
  EXPECT_NEAR(b.frictionCentre().norm(), 0.0, 1e-12);
  ASSERT_TRUE(b.contactFaceNormal().has_value());
  EXPECT_EQ(*b.contactFaceNormal(), Eigen::Vector2d(1.0, 0.0));  // back face, inward +x
}

// Three supports: statics fixes the loads. Supports (0.1, 0), (-0.1, 0.1), (-0.1, -0.1): moment
// balance about y gives N1 = 2 * N2 = 2 * N3, so N = m g (1/2, 1/4, 1/4).
TEST(Body, ThreeSupportsAreDeterminate) {
  const Body b(2.0, 0.03, {0.3, 0.3}, {-0.15, 0.0},
               {{{0.1, 0.0}, 0.3, {}}, {{-0.1, 0.1}, 0.3, {}}, {{-0.1, -0.1}, 0.3, {}}});
  const double w = 2.0 * kGravity;
  EXPECT_NEAR(b.supports()[0].normal_force, w / 2, 1e-9);
  EXPECT_NEAR(b.supports()[1].normal_force, w / 4, 1e-9);
  EXPECT_NEAR(b.supports()[2].normal_force, w / 4, 1e-9);
}

// Four supports not symmetric about the centre of mass: equal shares would tip the body; the loads
// must be consistent, and the least-squares correction of equal shares (checked by optimality:
// the correction is orthogonal to the null space of the balance equations).
TEST(Body, AsymmetricLayoutGetsTheNearestConsistentLoads) {
  const Body b(2.0, 0.03, {0.4, 0.3}, {-0.2, 0.0},
               {{{0.2, 0.15}, 0.3, {}},
                {{-0.1, 0.15}, 0.3, {}},
                {{-0.1, -0.15}, 0.3, {}},
                {{0.2, -0.15}, 0.3, {}}});
  expectBalanced(b);
  // The deviation from equal shares must have no component in the null space of the balance
  // equations [1; x; y] N = (m g, 0, 0): that is what nearest (least squares) means.
  Eigen::Matrix<double, 3, 4> A;
  Eigen::Vector4d dev;
  for (int i = 0; i < 4; ++i) {
    A.col(i) << 1.0, b.supports()[i].position.x(), b.supports()[i].position.y();
    dev(i) = b.supports()[i].normal_force - 2.0 * kGravity / 4;
  }
  Eigen::FullPivLU<Eigen::Matrix<double, 3, 4>> lu(A);
  const Eigen::MatrixXd null = lu.kernel();
  EXPECT_NEAR((null.transpose() * dev).norm(), 0.0, 1e-9);
  EXPECT_GT(dev.norm(), 0.1);  // they really differ from equal shares
}

TEST(Body, GivenWeightsOverrideAndMustBalance) {
  const std::string ok = kHead +
                         "supports:\n  - {x: 0.1, y: 0.0, mu: 0.3, weight: 0.5}\n"
                         "  - {x: -0.1, y: 0.1, mu: 0.3, weight: 0.25}\n  - {x: -0.1, y: -0.1, mu: "
                         "0.3, weight: 0.25}\n";
  const Body b = Body::fromYamlString(ok);
  EXPECT_NEAR(b.supports()[0].normal_force, kGravity, 1e-12);
  // Symmetric square, unequal weights: load centre off the centre of mass -> refused.
  expectError(kHead +
                  "supports:\n  - {x: 0.15, y: 0.15, mu: 0.3, weight: 0.4}\n"
                  "  - {x: -0.15, y: 0.15, mu: 0.3, weight: 0.2}\n  - {x: -0.15, y: -0.15, mu: "
                  "0.3, weight: 0.2}\n"
                  "  - {x: 0.15, y: -0.15, mu: 0.3, weight: 0.2}\n",
              "cannot balance");
  expectError(kHead +
                  "supports:\n  - {x: 0.15, y: 0.15, mu: 0.3, weight: 0.25}\n"
                  "  - {x: -0.15, y: 0.15, mu: 0.3}\n  - {x: -0.15, y: -0.15, mu: 0.3}\n",
              "all or none");
}

TEST(Body, GridFillsTheFootprintWithUniformPressure) {
  const Body b = Body::fromYamlString(kHead + "support_grid: {nx: 5, ny: 3, mu: 0.4}\n");
  ASSERT_EQ(b.supports().size(), 15u);
  for (const auto& s : b.supports()) {
    EXPECT_NEAR(s.normal_force, 2.0 * kGravity / 15, 1e-9);
    EXPECT_LT(std::abs(s.position.x()), 0.15);
    EXPECT_LT(std::abs(s.position.y()), 0.15);
  }
  expectBalanced(b);
}

TEST(Body, BadInputNamesTheField) {
  expectError("mass: [", "malformed YAML");
  expectError(kHead + "supports: []\n", "supports");
  expectError("inertia: 0.03\nfootprint: [0.3, 0.3]\ncontact: [-0.15, 0.0]\n" + kSupports,
              "mass: missing");
  expectError(
      "mass: -2.0\ninertia: 0.03\nfootprint: [0.3, 0.3]\ncontact: [-0.15, 0.0]\n" + kSupports,
      "mass: must be > 0");
  expectError(
      "mass: .nan\ninertia: 0.03\nfootprint: [0.3, 0.3]\ncontact: [-0.15, 0.0]\n" + kSupports,
      "mass: must be a finite");
  expectError(
      "mass: heavy\ninertia: 0.03\nfootprint: [0.3, 0.3]\ncontact: [-0.15, 0.0]\n" + kSupports,
      "mass: must be a number");
  expectError(kHead + "mas: 3\n" + kSupports, "mas: unknown field");
  expectError(kHead, "supports: missing");
  expectError(kHead +
                  "supports:\n  - {x: 0.15, y: 0.15, mu: -0.3}\n  - {x: -0.15, y: 0.15, mu: 0.3}\n"
                  "  - {x: -0.15, y: -0.15, mu: 0.3}\n",
              "supports[0].mu");
  expectError(kHead +
                  "supports:\n  - {x: 0.15, y: 0.0, mu: 0.3}\n  - {x: 0.0, y: 0.0, mu: 0.3}\n"
                  "  - {x: -0.15, y: 0.0, mu: 0.3}\n",
              "collinear");
  expectError("mass: 2.0\ninertia: 0.03\nfootprint: [0.3, 0.3]\ncontact: [0.0, 0.0]\n" + kSupports,
              "contact");
  expectError("mass: 2.0\ninertia: 0.03\nfootprint: [0.3]\ncontact: [-0.15, 0.0]\n" + kSupports,
              "footprint");
  try {
    Body::fromYamlFile("/nonexistent/box.yaml");
    ADD_FAILURE();
  } catch (const BodyError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot be read"), std::string::npos);
  }
}

// The centre of mass outside the support polygon: no non-negative loads can carry the body.
TEST(Body, CentreOfMassOutsideTheSupportsIsRefused) {
  EXPECT_THROW(Body(2.0, 0.03, {0.3, 0.3}, {-0.15, 0.0},
                    {{{0.1, 0.1}, 0.3, {}}, {{0.14, 0.1}, 0.3, {}}, {{0.12, -0.1}, 0.3, {}}}),
               BodyError);
}

// A box whose mass sits off-centre (Fig. 2.29 moves weights): the footprint's centre is given in
// the body frame, contacts are checked against the shifted rectangle, and the loads still balance
// about the centre of mass (which the least-squares loads put at the body origin).
TEST(Body, OffCentreMassShiftsTheFootprint) {
  const Body b = Body::fromYamlString(
      "mass: 2.0\ninertia: 0.03\nfootprint: [0.3, 0.3]\nfootprint_center: [0.05, 0.0]\n"
      "contact: [-0.1, 0.0]\nsupports:\n  - {x: 0.2, y: 0.15, mu: 0.3}\n  - {x: -0.1, y: 0.15, mu: "
      "0.3}\n"
      "  - {x: -0.1, y: -0.15, mu: 0.3}\n  - {x: 0.2, y: -0.15, mu: 0.3}\n");
  expectBalanced(b);
  EXPECT_EQ(*b.contactFaceNormal(), Eigen::Vector2d(1.0, 0.0));
  // Moment balance about the y axis: 0.2 N_front = 0.1 N_back, so the back supports carry twice.
  EXPECT_NEAR(b.supports()[1].normal_force / b.supports()[0].normal_force, 2.0, 1e-9);
  EXPECT_NEAR(b.frictionCentre().norm(), 0.0, 1e-12);
  EXPECT_THROW(b.withContact({-0.15, 0.0}), BodyError);  // the old face is no longer the boundary
  expectError(
      "mass: 2.0\ninertia: 0.03\nfootprint: [0.3, 0.3]\nfootprint_center: [0.05]\n"
      "contact: [-0.1, 0.0]\n" +
          kSupports,
      "footprint_center");
}

// The built-in thesis box is the one config/box.yaml describes (Table 2.2), and moving its mass
// moves the friction centre to the same place in the box (1e-12: exact arithmetic up to rounding).
TEST(Body, ThesisBoxMatchesTheConfigFile) {
  const Body file = Body::fromYamlFile(kBox), box = Body::thesisBox();
  EXPECT_EQ(file.mass(), box.mass());
  EXPECT_EQ(file.inertia(), box.inertia());
  EXPECT_EQ(file.contact(), box.contact());
  ASSERT_EQ(file.supports().size(), box.supports().size());
  for (size_t i = 0; i < box.supports().size(); ++i) {
    EXPECT_EQ(file.supports()[i].position, box.supports()[i].position);
    EXPECT_NEAR(file.supports()[i].normal_force, box.supports()[i].normal_force, 1e-12);
  }
  const Body moved = Body::thesisBox({-0.05, 0.03});
  expectBalanced(moved);
  EXPECT_NEAR(
      (moved.frictionCentre() - moved.footprintCentre() - Eigen::Vector2d(-0.05, 0.03)).norm(), 0.0,
      1e-12);
}

// The canonical text identifies a body: equal bodies give equal text (also when a zero is -0, as in
// thesisBox's footprint centre), a different mass gives different text.
TEST(Body, CanonicalDescriptionIdentifiesTheBody) {
  EXPECT_EQ(Body::thesisBox().canonicalDescription(),
            Body::fromYamlFile(kBox).canonicalDescription());
  EXPECT_NE(Body::thesisBox().canonicalDescription(),
            Body::thesisBox().withDensityScaled(1.5).canonicalDescription());
}

// Values far outside the documented ranges (body.h, kMinBodyMass ...) are refused naming the
// field: mass 1e308 and footprint 1e200 silently gave omega = 0, mu 1e300 made `steady` abort
// (step size underflow). The limits themselves are accepted.
TEST(Body, AbsurdValuesAreRefusedNamingTheField) {
  const std::string tail = "footprint: [0.3, 0.3]\ncontact: [-0.15, 0.0]\n" + kSupports;
  expectError("mass: 1e308\ninertia: 0.03\n" + tail, "mass: must be in");
  expectError("mass: 1e-300\ninertia: 0.03\n" + tail, "mass: must be in");
  expectError("mass: 2.0\ninertia: 1e300\n" + tail, "inertia: must be in");
  expectError("mass: 1e-3\ninertia: 1e5\n" + tail,
              "radius of gyration");  // steady ran 1e4 s in vain
  EXPECT_NO_THROW(
      Body::fromYamlString("mass: 2.0\ninertia: 0.36\n" + tail));  // 2 kg * (0.3^2 + 0.3^2)
  expectError(
      "mass: 2.0\ninertia: 0.03\nfootprint: [1e200, 1e200]\ncontact: [-0.15, 0.0]\n" + kSupports,
      "footprint[0]: must be in");
  expectError(
      "mass: 2.0\ninertia: 0.03\nfootprint: [0.3, 1e-9]\ncontact: [-0.15, 0.0]\n" + kSupports,
      "footprint[1]: must be in");
  expectError(kHead +
                  "supports:\n  - {x: 0.15, y: 0.15, mu: 1e300}\n  - {x: -0.15, y: 0.15, mu: 0.3}\n"
                  "  - {x: -0.15, y: -0.15, mu: 0.3}\n",
              "supports[0].mu: must be <=");
  expectError(kHead +
                  "supports:\n  - {x: 1e150, y: 0.15, mu: 0.3}\n  - {x: -0.15, y: 0.15, mu: 0.3}\n"
                  "  - {x: -0.15, y: -0.15, mu: 0.3}\n",
              "supports[0].x: must be within");
  expectError(kHead + "support_grid: {nx: 2, ny: 2, mu: 1e300}\n", "mu: must be <=");
  expectError(kHead +
                  "supports:\n  - {x: 0.15, y: 0.15, mu: 0.3, weight: 1e300}\n  - {x: -0.15, y: "
                  "0.15, mu: 0.3, weight: 1}\n"
                  "  - {x: -0.15, y: -0.15, mu: 0.3, weight: 1}\n",
              "supports[0].weight");
  EXPECT_NO_THROW(Body(kMaxBodyMass, kMaxBodyInertia, {kMaxBodySize, kMaxBodySize},
                       {-kMaxBodySize / 2, 0.0},
                       Body::gridSupports({kMaxBodySize, kMaxBodySize}, 2, 2, kMaxFriction)));
  EXPECT_NO_THROW(Body(kMinBodyMass, kMinBodyInertia, {kMinBodySize, kMinBodySize},
                       {-kMinBodySize / 2, 0.0},
                       Body::gridSupports({kMinBodySize, kMinBodySize}, 2, 2, 0.3)));
}

// A repeated key and a second YAML document were silently dropped (yaml-cpp answers node[key] with
// the first pair; YAML::Load reads the first document only).
TEST(Body, DuplicateKeysAndSecondDocumentsAreRefused) {
  expectError(kHead + "mass: 3.0\n" + kSupports, "mass: duplicate key (line 5");
  expectError(
      kHead +
          "supports:\n  - {x: 0.15, y: 0.15, mu: 0.3, mu: 0.9}\n  - {x: -0.15, y: 0.15, mu: 0.3}\n"
          "  - {x: -0.15, y: -0.15, mu: 0.3}\n",
      "supports[0].mu: duplicate key");
  expectError(kHead + kSupports + "---\nmass: 5.0\n", "2 YAML documents");
  expectError(kHead + kSupports + "---\n", "2 YAML documents");
  EXPECT_NO_THROW(
      Body::fromYamlString("---\n" + kHead + kSupports + "...\n"));  // one explicit document
}

// A directory or a device as the body file: named, not read (a directory read as empty text, and
// /dev/zero was read until memory ran out).
TEST(Body, DirectoriesAndDevicesAreRefused) {
  const auto errorOf = [](const std::string& path) {
    try {
      Body::fromYamlFile(path);
    } catch (const BodyError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(errorOf(::testing::TempDir()).find("is a directory"), std::string::npos)
      << errorOf(::testing::TempDir());
  EXPECT_NE(errorOf("/dev/zero").find("not a regular file"), std::string::npos)
      << errorOf("/dev/zero");
}
