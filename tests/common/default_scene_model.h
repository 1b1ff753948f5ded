#pragma once
/// A small recognition model of the default tabletop's three objects (PRINGLES, PFANNER,
/// KAFFEEKANNE), rendered on the virtual turntable every 30 deg at 30 and 40 deg elevation
/// (the scene's camera looks down at 35 deg): quick to train, enough to recognise them there.
#include <vector>

#include "core/recognition/model.h"
#include "core/synth/turntable.h"

namespace rasor::test {

inline VfhModel defaultSceneModel() {
  synth::TurntableOptions o;
  o.step_deg = 30.f;
  o.elevations_deg = {30.f, 40.f};
  std::vector<TrainingView> views;
  for (const char* obj : {"PRINGLES", "PFANNER", "KAFFEEKANNE"})
    for (const auto& v : synth::turntableViews(o))
      views.push_back(makeTrainingView(synth::renderTurntableView(obj, v, o), obj, v.phi_deg, v.theta_deg, DescriptorParams{}));
  return trainModel(views, TrainOptions{});
}

}  // namespace rasor::test
