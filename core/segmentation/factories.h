#pragma once
/// Factory functions of the shipped algorithms; the registry lists them once.
#include <memory>

namespace rasor {
class Segmenter;
std::unique_ptr<Segmenter> makeEuclideanSegmenter();
std::unique_ptr<Segmenter> makeCbsSegmenter();
std::unique_ptr<Segmenter> makeLccpSegmenter();
std::unique_ptr<Segmenter> makeSciSegmenter();
std::unique_ptr<Segmenter> makeSpcSegmenter();
}  // namespace rasor
