#pragma once
/// The Refine box: recursive refinement of object candidates the recognition model does not
/// know (thesis section 3.6; `rasor-cli segment --refine ALG --depth D --min-points N`). Unknown
/// candidates are segmented again with the stage algorithm's defaults, down to the given depth;
/// touching candidates whose union is recognised are joined unless "Join" is off (`--no-join`).
#include <QGroupBox>

#include <optional>

#include "widgets/segmentation_worker.h"

class QCheckBox;
class QComboBox;
class QSpinBox;

namespace rasor {

class RefinePanel : public QGroupBox {
  Q_OBJECT

 public:
  explicit RefinePanel(QWidget* parent = nullptr);

  /// The refinement the box describes; nullopt while it is unchecked.
  std::optional<Refinement> refinement() const;
  /// Checks the box with this stage algorithm (registry name), depth and minimum candidate size.
  /// False for an unknown algorithm. Emits changed().
  bool setRefinement(const QString& algorithm, int depth, int min_points);
  /// Unchecks the box. Emits changed() when it was checked.
  void turnOff();
  /// Enables the box only with a recognition model, which refinement needs to tell known from
  /// unknown candidates; the tooltip says why it is disabled.
  void setModelAvailable(bool available);

 signals:
  /// The refinement changed (checked, unchecked, algorithm, depth, size or join).
  void changed();

 private:
  QComboBox* algorithm_ = nullptr;
  QSpinBox* depth_ = nullptr;
  QSpinBox* min_points_ = nullptr;
  QCheckBox* join_ = nullptr;
};

}  // namespace rasor
