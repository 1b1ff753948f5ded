#include "core/scoring/annotation_score.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "core/common/error.h"

namespace rasor {

std::vector<int> greedySubsequence(const std::vector<std::string>& sub, const std::vector<std::string>& seq, int start) {
  std::vector<int> out;
  if (sub.empty()) return out;
  std::size_t k = 0;
  for (int i = std::max(0, start); i < static_cast<int>(seq.size()) && k < sub.size(); ++i)
    if (seq[i] == sub[k]) {
      out.push_back(i);
      ++k;
    }
  if (k < sub.size()) out.clear();
  return out;
}

std::vector<ShortestMatchStep> shortestMatchTrace(const std::vector<std::string>& sub, const std::vector<std::string>& seq, int* best) {
  std::vector<ShortestMatchStep> trace;
  int winner = -1;
  for (int start = 0; start <= static_cast<int>(seq.size()); ++start) {
    const auto idx = greedySubsequence(sub, seq, start);
    ShortestMatchStep s;
    s.start = start;
    s.found = !idx.empty();
    if (s.found) s.span = idx.back() - start + 1;
    trace.push_back(s);
    if (!s.found) break;  // a shorter suffix cannot contain it either
    // `<=`: on equal spans the later window wins, as in the thesis' search.
    if (winner < 0 || s.span <= trace[winner].span) winner = static_cast<int>(trace.size()) - 1;
  }
  if (best) *best = winner;
  return trace;
}

double normalisedQ(double q) {
  if (std::isnan(q) || q < 1.0) return 0.0;
  if (std::isinf(q)) return 1.0;
  return 1.0 - 1.0 / q;
}

namespace {

/// Length of the longest common sub-sequence of the two name sequences.
int lcsLength(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  std::vector<int> prev(b.size() + 1, 0), cur(b.size() + 1, 0);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = a[i - 1] == b[j - 1] ? prev[j - 1] + 1 : std::max(prev[j], cur[j - 1]);
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

}  // namespace

std::vector<AnnotationMatch> matchAnnotation(const std::vector<std::string>& annotation, const std::vector<RecognisedName>& recognised) {
  constexpr std::size_t kMaxAnnotation = 24;
  if (annotation.size() > kMaxAnnotation)
    throw ParameterError("annotation", "objects", "has " + std::to_string(annotation.size()) + " objects; at most " +
                                                      std::to_string(kMaxAnnotation) + " are supported");
  std::vector<std::string> names;
  names.reserve(recognised.size());
  for (const auto& r : recognised) names.push_back(r.name);
  const int n = static_cast<int>(annotation.size());
  const int L = lcsLength(annotation, names);
  std::vector<AnnotationMatch> out;
  if (L == 0) return out;

  // Every L-subset of annotation indices in lexicographic order; keep those occurring in order.
  std::set<std::vector<std::string>> seen;
  std::vector<int> comb(L);
  for (int i = 0; i < L; ++i) comb[i] = i;
  while (true) {
    std::vector<std::string> sub;
    for (int i : comb) sub.push_back(annotation[i]);
    if (seen.insert(sub).second) {
      int best = -1;
      const auto trace = shortestMatchTrace(sub, names, &best);
      if (best >= 0) {
        AnnotationMatch m;
        m.annotation_indices = comb;
        m.recognition_indices = greedySubsequence(sub, names, trace[best].start);
        m.begin = m.recognition_indices.front();
        m.end = m.recognition_indices.back() + 1;
        for (int r : m.recognition_indices) m.score += normalisedQ(recognised[r].q);
        out.push_back(std::move(m));
      }
    }
    // Next combination.
    int i = L - 1;
    while (i >= 0 && comb[i] == n - L + i) --i;
    if (i < 0) break;
    ++comb[i];
    for (int j = i + 1; j < L; ++j) comb[j] = comb[j - 1] + 1;
  }
  return out;
}

AnnotationScore scoreAnnotation(const std::vector<std::string>& annotation, const std::vector<RecognisedName>& recognised) {
  AnnotationScore s;
  s.annotated = static_cast<int>(annotation.size());
  s.matches = matchAnnotation(annotation, recognised);
  if (s.matches.empty()) return s;
  s.matched = static_cast<int>(s.matches.front().annotation_indices.size());
  double sum = 0;
  for (const auto& m : s.matches) sum += m.score;
  s.score = sum / static_cast<double>(s.matches.size());
  return s;
}

}  // namespace rasor
