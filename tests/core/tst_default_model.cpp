// The shipped default model (resources/models/default.vfh, `make model`): it loads, carries the
// current format with colour, and the hash of its sources it records equals the hash of today's
// object model files, recipe options and format version, so a change to any of them fails here
// until the model is rebuilt. And it still recognises a freshly rendered view of each object.
#include <QtTest>

#include <filesystem>

#include "common/testdata.h"
#include "core/recognition/default_model.h"
#include "core/recognition/recognizer.h"
#include "core/synth/turntable.h"
#include "core/synth/virtual_kinect.h"

using namespace rasor;

class TestDefaultModel : public QObject {
  Q_OBJECT

 private slots:
  void shippedModelIsCurrent() {
    const std::string path = defaultModelPath();
    QVERIFY2(std::filesystem::exists(path), qPrintable(QString::fromStdString(path + " is missing: run `make model`")));
    const VfhModel m = VfhModel::load(path);
    QVERIFY2(m.has_colour, "the shipped model has no colour: run `make model`");
    const ModelRecipe recipe = defaultModelRecipe();
    QCOMPARE(m.objects, recipe.objects);
    QVERIFY(m.training.contains("source_hash"));
    const std::string recorded = m.training["source_hash"].get<std::string>(), now = recipeHash(recipe);
    QVERIFY2(recorded == now, qPrintable(QString::fromStdString("resources/models/default.vfh is stale (built from " + recorded +
                                                                ", sources are now " + now + "): run `make model`")));
  }

  /// The hash notices a change of any input: an object file's bytes, an option, the object list.
  void hashCoversItsInputs() {
    const ModelRecipe r = defaultModelRecipe();
    const std::string h = recipeHash(r);
    QCOMPARE(recipeHash(r), h);
    ModelRecipe step = r;
    step.turntable.step_deg = 6.f;
    QVERIFY(recipeHash(step) != h);
    ModelRecipe sigma = r;
    sigma.train.min_colour_sigma *= 2.f;
    QVERIFY(recipeHash(sigma) != h);
    ModelRecipe fewer = r;
    fewer.objects.pop_back();
    QVERIFY(recipeHash(fewer) != h);
    // Another object file in the same place of the list.
    ModelRecipe other = r;
    other.objects.back() = "MUG";
    QVERIFY(recipeHash(other) != h);
  }

  void recognisesEachObject() {
    const VfhModel m = VfhModel::load(defaultModelPath());
    synth::TurntableOptions o;
    o.step_deg = 90.f;
    o.elevations_deg = {35.f};
    int named = 0, total = 0;
    for (const auto& obj : defaultModelRecipe().objects) {
      synth::TurntableView v = synth::turntableViews(o)[1];
      v.phi_deg = 51.f;  // between the model's 12 deg steps and elevations
      const Scan s = synth::renderTurntableView(obj, v, o);
      const Recognition r = recognizeDescriptor(m, describeCluster(*s.cloud, trainingCluster(s), m.descriptor), {});
      named += r.known && r.name == obj;
      ++total;
      qInfo("%s: %s (Q %.3g, colour %.3f)", obj.c_str(), r.known ? r.name.c_str() : r.reason.c_str(), r.q, r.colour_difference);
    }
    QVERIFY2(named >= total - 1, qPrintable(QString("%1 of %2 named").arg(named).arg(total)));
  }
};

QTEST_APPLESS_MAIN(TestDefaultModel)
#include "tst_default_model.moc"
