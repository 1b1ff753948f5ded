// Known-answer tests for the annotation matching of the recognition-based score: every row of
// the thesis' Table 4.2 (annotation 3 2 4 1) and the trace of Table 4.3.
#include <QtTest>

#include <cmath>

#include "core/common/error.h"
#include "core/scoring/annotation_score.h"

using namespace rasor;

namespace {

std::vector<std::string> seq(const char* s) {
  std::vector<std::string> out;
  for (const char* c = s; *c; ++c)
    if (*c != ' ') out.emplace_back(1, *c);
  return out;
}

/// Recognised objects with distinct quotients so the test sees which ones were summed:
/// object i gets Q = 2 + i, i.e. normalisedQ = 1 - 1/(2 + i).
std::vector<RecognisedName> recog(const char* s) {
  std::vector<RecognisedName> out;
  int i = 0;
  for (const auto& n : seq(s)) out.push_back({n, 2.0 + i++});
  return out;
}

double nq(int i) { return 1.0 - 1.0 / (2.0 + i); }

}  // namespace

class TestAnnotationScore : public QObject {
  Q_OBJECT
 private slots:
  void normalisation() {
    QCOMPARE(normalisedQ(1.0), 0.0);
    QCOMPARE(normalisedQ(0.5), 0.0);
    QCOMPARE(normalisedQ(2.0), 0.5);
    QCOMPARE(normalisedQ(10.0), 0.9);
    QCOMPARE(normalisedQ(std::nan("")), 0.0);
    QCOMPARE(normalisedQ(INFINITY), 1.0);
    double prev = 0;
    for (double q = 1.01; q < 1000; q *= 1.3) {
      const double v = normalisedQ(q);
      QVERIFY(v > prev && v < 1.0);
      prev = v;
    }
  }

  // Row 1: 3 2 5 1 4 1 -> 3 2 . . 4 1 (the 5 1 in between are false positives).
  void table42Row1() {
    const auto s = scoreAnnotation(seq("3241"), recog("3 2 5 1 4 1"));
    QCOMPARE(s.matches.size(), std::size_t(1));
    QCOMPARE(s.matched, 4);
    QCOMPARE(s.matches[0].recognition_indices, (std::vector<int>{0, 1, 4, 5}));
    QCOMPARE(s.matches[0].annotation_indices, (std::vector<int>{0, 1, 2, 3}));
    QVERIFY(std::fabs(s.score - (nq(0) + nq(1) + nq(4) + nq(5))) < 1e-12);
  }

  // Row 2: 3 2 3 2 4 1 -> the shortest window . . 3 2 4 1, not the greedy 3 2 . . 4 1.
  void table42Row2() {
    const auto s = scoreAnnotation(seq("3241"), recog("3 2 3 2 4 1"));
    QCOMPARE(s.matches.size(), std::size_t(1));
    QCOMPARE(s.matches[0].recognition_indices, (std::vector<int>{2, 3, 4, 5}));
    QCOMPARE(s.matches[0].begin, 2);
    QCOMPARE(s.matches[0].end, 6);
    QVERIFY(std::fabs(s.score - (nq(2) + nq(3) + nq(4) + nq(5))) < 1e-12);
  }

  // Row 3: 1 2 5 4 1 3 -> 3 was not recognised in place: . 2 . 4 1 . matches 2 4 1.
  void table42Row3() {
    const auto s = scoreAnnotation(seq("3241"), recog("1 2 5 4 1 3"));
    QCOMPARE(s.matches.size(), std::size_t(1));
    QCOMPARE(s.matched, 3);
    QCOMPARE(s.matches[0].annotation_indices, (std::vector<int>{1, 2, 3}));
    QCOMPARE(s.matches[0].recognition_indices, (std::vector<int>{1, 3, 4}));
    QVERIFY(std::fabs(s.score - (nq(1) + nq(3) + nq(4))) < 1e-12);
  }

  // Row 4: 4 1 5 4 3 2 -> two equally good matches (4 1 at the start, 3 2 at the end): mean.
  void table42Row4() {
    const auto s = scoreAnnotation(seq("3241"), recog("4 1 5 4 3 2"));
    QCOMPARE(s.matches.size(), std::size_t(2));
    QCOMPARE(s.matched, 2);
    QCOMPARE(s.matches[0].annotation_indices, (std::vector<int>{0, 1}));
    QCOMPARE(s.matches[0].recognition_indices, (std::vector<int>{4, 5}));
    QCOMPARE(s.matches[1].annotation_indices, (std::vector<int>{2, 3}));
    QCOMPARE(s.matches[1].recognition_indices, (std::vector<int>{0, 1}));
    const double a = nq(4) + nq(5), b = nq(0) + nq(1);
    QVERIFY(std::fabs(s.score - 0.5 * (a + b)) < 1e-12);
  }

  // Table 4.3: the search for 3 2 4 1 in 3 2 3 2 4 1, dropping the first element each time.
  void table43() {
    int best = -1;
    const auto t = shortestMatchTrace(seq("3241"), seq("323241"), &best);
    QCOMPARE(t.size(), std::size_t(4));
    QVERIFY(t[0].found && t[1].found && t[2].found && !t[3].found);
    QCOMPARE(t[0].start, 0);
    QCOMPARE(t[3].start, 3);
    QCOMPARE(t[0].span, 6);
    QCOMPARE(t[2].span, 4);
    QCOMPARE(best, 2);  // call 3 wins
  }

  void shortestPrefersCompactEarlyWindow() {
    // The thesis' "last found" rule would take the late, long window; ours the compact one.
    int best = -1;
    const auto t = shortestMatchTrace(seq("AB"), seq("ABAxxxxB"), &best);
    QCOMPARE(best, 0);
    QCOMPARE(t[best].span, 2);
  }

  void edgeCases() {
    QCOMPARE(scoreAnnotation(seq("3241"), {}).score, 0.0);
    QCOMPARE(scoreAnnotation({}, recog("1 2")).matches.size(), std::size_t(0));
    const auto none = scoreAnnotation(seq("12"), recog("3 4 5"));
    QCOMPARE(none.matched, 0);
    QCOMPARE(none.score, 0.0);
    // A rejected-level Q adds nothing; the score never exceeds the annotated count.
    std::vector<RecognisedName> r{{"1", 1.0}, {"2", 1e9}};
    const auto s = scoreAnnotation(seq("12"), r);
    QVERIFY(s.score > 0.99 && s.score <= 2.0);
    // Duplicate names in the annotation give one result per distinct name sequence.
    const auto d = scoreAnnotation(seq("121"), recog("1"));
    QCOMPARE(d.matches.size(), std::size_t(1));
    std::vector<std::string> big(25, "x");
    QVERIFY_THROWS_EXCEPTION(ParameterError, scoreAnnotation(big, recog("x")));
  }
};

QTEST_APPLESS_MAIN(TestAnnotationScore)
#include "tst_annotation_score.moc"
