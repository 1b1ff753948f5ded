#pragma once
/// The thesis' recognition-based segmentation score (sections 3.3 and 4.2.2): the objects a
/// scene's annotation names (left to right from the sensor) are matched against the objects
/// recognised in a segmented scan (also left to right), and the normalised recognition quotients
/// Q of the matched objects are summed.
///
/// Matching rules, as the thesis derives them from Tables 4.2 and 4.3:
/// - false positives between matched objects are ignored (the annotation only has to appear as a
///   sub-sequence of the recognition, not as a contiguous run);
/// - annotated objects that were not recognised are skipped: among all sub-sequences of the
///   annotation that occur in the recognition, only those with the most objects count;
/// - for each such annotation sub-sequence, the shortest window of the recognition containing it
///   wins (objects of a scene stand together, so a compact match is the likely one);
/// - several different annotation sub-sequences of that size are equally plausible, so the score
///   is the mean over them.
///
/// The thesis finds the most-objects sub-sequences by recursion with a result table; the set of
/// results is the same as enumerating every annotation sub-sequence whose length is the longest
/// common sub-sequence of the two name sequences, which is what matchAnnotation does (bounded work,
/// no recursion). Sub-sequences with identical names are one result (the thesis overwrites them).
#include <string>
#include <vector>

namespace rasor {

/// One object recognised in a scan, in left-to-right order.
struct RecognisedName {
  std::string name;
  double q = 0;  ///< recognition quotient Q (thesis eq. 3.8); >= 1 for accepted recognitions
};

/// One way of mapping the annotation onto the recognition.
struct AnnotationMatch {
  std::vector<int> annotation_indices;   ///< matched annotated objects (indices into the annotation)
  std::vector<int> recognition_indices;  ///< the recognised object each was matched to (same order)
  int begin = 0, end = 0;                ///< recognition window [begin, end) the match spans
  double score = 0;                      ///< sum of normalisedQ over the matched recognised objects
};

/// One call of the shortest-window search (Table 4.3): the recognition from `start` on is searched
/// for the annotation sub-sequence.
struct ShortestMatchStep {
  int start = 0;
  bool found = false;
  int span = 0;  ///< length of the window the greedy search spans from `start` (0 when not found)
};

/// Leftmost greedy occurrence of `sub` as a sub-sequence of `seq[start..]`: indices into `seq`, or
/// empty when `sub` does not occur (or is empty).
std::vector<int> greedySubsequence(const std::vector<std::string>& sub, const std::vector<std::string>& seq, int start = 0);

/// The shortest-window search of Table 4.3 for `sub` in `seq`: the search is repeated with the
/// first element removed for as long as `sub` is still found; the trace ends with the first call
/// that fails. The thesis takes the last successful call; we take the successful call with the
/// smallest span, the later one on ties. Both agree whenever the later windows are not longer
/// (every example in the thesis), ours also prefers a compact early window over a long late one.
/// Returns the trace; `best` (if given) receives the index of the winning step or -1.
std::vector<ShortestMatchStep> shortestMatchTrace(const std::vector<std::string>& sub, const std::vector<std::string>& seq,
                                                  int* best = nullptr);

/// Maps a recognition quotient Q to [0, 1]: 1 - 1/Q for Q >= 1, else 0. Q is the posterior of the
/// match over its prior 1/n_d (eq. 3.8), so 1 - 1/Q is the share of the posterior that exceeds
/// the prior: 0 at the rejection threshold Q = 1, strictly increasing, approaching 1 for
/// unambiguous matches (Q = 2 -> 0.5, Q = 10 -> 0.9). Non-finite or NaN Q maps to 0 (NaN) or 1 (+inf).
double normalisedQ(double q);

/// All most-objects matches of `annotation` in `recognised` (see the file comment), each with its
/// shortest window and score; empty when no annotated object was recognised. Throws
/// ParameterError for annotations longer than 24 objects (the enumeration is combinatorial).
std::vector<AnnotationMatch> matchAnnotation(const std::vector<std::string>& annotation, const std::vector<RecognisedName>& recognised);

/// Score of one scan.
struct AnnotationScore {
  double score = 0;     ///< mean over `matches` of their scores; 0 without a match. <= annotated
  int annotated = 0;    ///< number of annotated objects
  int matched = 0;      ///< annotated objects found in each of the matches
  std::vector<AnnotationMatch> matches;
};

/// Scores a recognition against an annotation (thesis eq. 3.9 with the normalised Q).
AnnotationScore scoreAnnotation(const std::vector<std::string>& annotation, const std::vector<RecognisedName>& recognised);

}  // namespace rasor
