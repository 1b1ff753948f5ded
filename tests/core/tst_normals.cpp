// Known answers for the grid k-NN normals (core/geometry/normals.h): a tilted plane, a sphere,
// agreement with a brute-force k-nearest search wherever the k-th neighbour lies within one
// cell, and NaN where a point has too few neighbours.
#include <QtTest>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "core/common/random.h"
#include "core/geometry/normals.h"

using namespace rasor;

namespace {

PointT point(float x, float y, float z) {
  PointT p;
  p.x = x, p.y = y, p.z = z;
  p.r = p.g = p.b = 128;
  p.a = 255;
  return p;
}

/// Normal of the k nearest points of cloud[i] (itself included) by a full scan.
Eigen::Vector3f bruteForceNormal(const Cloud& c, std::size_t i, int k, float& kth) {
  std::vector<std::pair<float, std::size_t>> d;
  const Eigen::Vector3f p = c.points[i].getVector3fMap();
  for (std::size_t j = 0; j < c.size(); ++j) d.emplace_back((c.points[j].getVector3fMap() - p).squaredNorm(), j);
  std::sort(d.begin(), d.end());
  kth = std::sqrt(d[k - 1].first);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int n = 0; n < k; ++n) mean += c.points[d[n].second].getVector3fMap().cast<double>();
  mean /= k;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int n = 0; n < k; ++n) {
    const Eigen::Vector3d v = c.points[d[n].second].getVector3fMap().cast<double>() - mean;
    cov += v * v.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  return es.eigenvectors().col(0).cast<float>().normalized();
}

double angleDeg(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  return std::acos(std::min(1.0, std::fabs(double(a.normalized().dot(b.normalized()))))) * 180.0 / M_PI;
}

}  // namespace

class TestNormals : public QObject {
  Q_OBJECT

 private slots:
  void tiltedPlane() {
    // z = 1 + 0.1 x on a 1 cm grid: the normal is (-0.1, 0, 1) normalised, towards the sensor.
    Cloud c;
    for (int i = 0; i < 30; ++i)
      for (int j = 0; j < 30; ++j) c.push_back(point(0.01f * i, 0.01f * j, 1.f + 0.001f * i));
    const auto n = estimateNormalsKnn(c, 10, 0.01f);
    const Eigen::Vector3f want = Eigen::Vector3f(-0.1f, 0.f, 1.f).normalized();
    for (std::size_t i = 0; i < c.size(); ++i) {
      QVERIFY(n[i].allFinite());
      QVERIFY2(angleDeg(n[i], want) < 0.05, qPrintable(QString("point %1: %2 deg").arg(i).arg(angleDeg(n[i], want))));
      QVERIFY(n[i].dot(c.points[i].getVector3fMap()) < 0.f);  // oriented towards the origin
      QVERIFY(std::fabs(n[i].norm() - 1.f) < 1e-5f);
    }
    // facingUp agrees: the plane is 5.7 deg off the view axis.
    const auto up = facingUp(c, Eigen::Vector3f(0, 0, -1), 10, 0.01f, float(10.0 * M_PI / 180.0));
    const auto steep = facingUp(c, Eigen::Vector3f(0, 0, -1), 10, 0.01f, float(3.0 * M_PI / 180.0));
    QCOMPARE(std::count(up.begin(), up.end(), 1), std::ptrdiff_t(c.size()));
    QCOMPARE(std::count(steep.begin(), steep.end(), 1), std::ptrdiff_t(0));
  }

  void sphereNormalsAreRadial() {
    // The front half of a 10 cm sphere, evenly sampled (Fibonacci lattice, about 5 mm apart):
    // every normal within a few degrees of the radius.
    Cloud c;
    const Eigen::Vector3f centre(0.f, 0.f, 1.f);
    const int total = 5000;
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < total; ++i) {
      const double z = 1.0 - 2.0 * (i + 0.5) / total, r = std::sqrt(1.0 - z * z), phi = golden * i;
      if (z > 0) continue;  // the half facing the sensor at the origin
      const Eigen::Vector3f p = centre + 0.1f * Eigen::Vector3f(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z));
      c.push_back(point(p.x(), p.y(), p.z()));
    }
    const auto n = estimateNormalsKnn(c, 10, 0.02f);
    int finite = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!n[i].allFinite()) continue;
      ++finite;
      const Eigen::Vector3f radial = c.points[i].getVector3fMap() - centre;
      QVERIFY2(angleDeg(n[i], radial) < 3.0, qPrintable(QString("point %1: %2 deg").arg(i).arg(angleDeg(n[i], radial))));
    }
    QCOMPARE(finite, int(c.size()));
  }

  void matchesBruteForceWithinOneCell() {
    // A noisy, irregular surface (seeded): wherever the k-th neighbour is closer than one cell,
    // the grid search must have found the same k points as a full scan.
    SplitMix rng(7);
    Cloud c;
    for (int i = 0; i < 1500; ++i) {
      const float x = float(rng.uniform()) * 0.3f, y = float(rng.uniform()) * 0.3f;
      const float z = 1.f + 0.2f * x * x + 0.1f * std::sin(10.f * y) + 0.002f * float(rng.uniform());
      c.push_back(point(x, y, z));
    }
    const float cell = 0.02f;
    const int k = 10;
    const auto n = estimateNormalsKnn(c, k, cell);
    int compared = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      float kth = 0;
      const Eigen::Vector3f want = bruteForceNormal(c, i, k, kth);
      if (!(kth < cell)) continue;
      ++compared;
      QVERIFY(n[i].allFinite());
      QVERIFY2(angleDeg(n[i], want) < 0.05, qPrintable(QString("point %1: %2 deg").arg(i).arg(angleDeg(n[i], want))));
    }
    QVERIFY2(compared > 1400, qPrintable(QString::number(compared)));
  }

  void subsetGivesTheWholeCloudsNormals() {
    // Normals asked for a subset (every third point, and a block) are bit for bit those of the
    // whole cloud, found among all points; the others stay NaN.
    SplitMix rng(11);
    Cloud c;
    for (int i = 0; i < 3000; ++i) {
      const float x = float(rng.uniform()) * 0.4f, y = float(rng.uniform()) * 0.4f;
      c.push_back(point(x, y, 1.f + 0.1f * std::sin(8.f * x) + 0.003f * float(rng.uniform())));
    }
    const auto all = estimateNormalsKnn(c, 10, 0.02f);
    std::vector<int> only;
    for (int i = 0; i < 3000; ++i)
      if (i % 3 == 0 || (i >= 1000 && i < 1400)) only.push_back(i);
    const auto some = estimateNormalsKnn(c, 10, 0.02f, &only);
    QCOMPARE(some.size(), c.size());
    std::vector<char> asked(c.size(), 0);
    for (int i : only) asked[i] = 1;
    int same = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!asked[i]) {
        QVERIFY(!some[i].allFinite());
        continue;
      }
      QVERIFY(all[i].allFinite());
      QVERIFY2(some[i] == all[i], qPrintable(QString("point %1").arg(i)));
      ++same;
    }
    QCOMPARE(same, int(only.size()));
  }

  void fewNeighboursAndInvalidPointsGiveNaN() {
    Cloud c;
    c.push_back(point(0.f, 0.f, 1.f));
    c.push_back(point(0.005f, 0.f, 1.f));  // two points only: no plane
    c.push_back(point(1.f, 1.f, 2.f));     // alone
    const float nan = std::numeric_limits<float>::quiet_NaN();
    c.push_back(point(nan, nan, nan));
    const auto n = estimateNormalsKnn(c, 10, 0.01f);
    QCOMPARE(n.size(), c.size());
    for (const auto& v : n) QVERIFY(!v.allFinite());
    QVERIFY(estimateNormalsKnn(Cloud{}, 10, 0.01f).empty());
  }
};

QTEST_APPLESS_MAIN(TestNormals)
#include "tst_normals.moc"
