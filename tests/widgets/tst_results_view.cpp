// The results view on a real (small) sweep of a synthetic tabletop: heat-map table with the
// matrix, sorting by a column, double-click asks for that scene and set, CSV/PNG/SVG export, and
// a clear error for a folder that is not a sweep.
#include <QSignalSpy>
#include <QTableView>
#include <QComboBox>
#include <QGroupBox>
#include <QPushButton>
#include <QtTest>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/synthetic_tabletop.h"
#include "common/testdata.h"
#include "core/experiments/sweep.h"
#include "widgets/main_window.h"
#include "widgets/parameter_panel.h"
#include "widgets/parameter_set_picker.h"
#include "widgets/results_view.h"

using namespace rasor;
namespace fs = std::filesystem;

class TestResultsView : public QObject {
  Q_OBJECT
  std::string out_;

 private slots:
  void initTestCase() {
    const std::string data = test::outputPath("results_view_scenes");
    out_ = test::outputPath("results_view_sweep");
    fs::remove_all(data);
    fs::remove_all(out_);
    fs::create_directories(data);
    const Scan s = test::syntheticTabletop(0.005f);
    saveLabelledPcd(data + "/a.pcd", *s.cloud, {{"label", &s.gt_labels}});
    saveLabelledPcd(data + "/b.pcd", *s.cloud, {{"label", &s.gt_labels}});
    const nlohmann::json j = {{"algorithm", "euclidean"},
                              {"grid", {{"cluster_tolerance", {0.02, 0.1, 0.15}}}},
                              {"scenes", {data}},
                              {"scores", {"percent75"}}};
    SweepOptions o;
    o.out_dir = out_;
    runSweep(parseExperimentDefinition(j, "def.json", data), o);
  }

  void showsSortsAndOpens() {
    qRegisterMetaType<rasor::ParameterSet>("rasor::ParameterSet");
    ResultsView view;
    QString error;
    QVERIFY2(view.openFolder(QString::fromStdString(out_), &error), qPrintable(error));
    QAbstractItemModel* m = view.table()->model();
    QCOMPARE(m->rowCount(), 2);
    QCOMPARE(m->columnCount(), 3);
    QCOMPARE(m->headerData(0, Qt::Horizontal).toString(), QString("euclidean-0"));
    QCOMPARE(m->headerData(1, Qt::Vertical).toString(), QString("b"));
    QCOMPARE(m->index(0, 0).data().toString(), QString("1.000"));  // 2 cm finds the three boxes
    QVERIFY(m->index(0, 1).data(Qt::UserRole).toDouble() < 0.5);   // 10 cm joins them
    QVERIFY(m->index(0, 0).data(Qt::BackgroundRole).value<QColor>() != m->index(0, 1).data(Qt::BackgroundRole).value<QColor>());
    // Sorting the table by a column reorders rows, not the data behind them.
    view.table()->sortByColumn(0, Qt::DescendingOrder);
    QCOMPARE(m->index(0, 0).data(Qt::UserRole).toDouble(), 1.0);
    view.model()->setNormalized(true);
    QCOMPARE(m->index(0, 0).data().toString(), QString("100.0"));

    QSignalSpy spy(&view, &ResultsView::experimentRequested);
    emit view.table()->doubleClicked(m->index(1, 2));
    QCOMPARE(spy.count(), 1);
    const QString scene_row = m->headerData(1, Qt::Vertical).toString();
    QVERIFY(spy.at(0).at(0).toString().endsWith(scene_row + ".pcd"));
    QCOMPARE(spy.at(0).at(1).value<rasor::ParameterSet>().number("cluster_tolerance"), 0.15);

    const QString base = QString::fromStdString(test::outputPath("results_view_export"));
    QVERIFY2(view.exportCsv(base + ".csv", &error), qPrintable(error));
    std::ifstream csv((base + ".csv").toStdString());
    std::string header;
    std::getline(csv, header);
    QCOMPARE(QString::fromStdString(header), QString("scene,group,euclidean-0,euclidean-1,euclidean-2"));
    QVERIFY2(view.exportChart("votes", base + "-votes", &error), qPrintable(error));
    QVERIFY(fs::file_size((base + "-votes.png").toStdString()) > 5000);
    QVERIFY(fs::file_size((base + "-votes.svg").toStdString()) > 1000);
    QVERIFY(!view.exportChart("pie", base, &error) && error.contains("pie"));
  }

  /// The main window opens the results and a double-click shows that scan with that set.
  void mainWindowOpensTheChosenExperiment() {
    MainWindow w;
    w.setErrorDialogsEnabled(false);
    QVERIFY(!w.openResults(QString::fromStdString(test::outputPath("no_such_sweep"))));
    QVERIFY(w.lastError().contains("no_such_sweep"));
    QVERIFY2(w.openResults(QString::fromStdString(out_)), qPrintable(w.lastError()));
    ResultsView* view = w.resultsView();
    QVERIFY(view);
    QSignalSpy shown(&w, &MainWindow::segmentationShown);
    // Column 1 is the 10 cm tolerance that joins the three boxes into one object.
    QAbstractItemModel* m = view->table()->model();
    emit view->table()->doubleClicked(m->index(0, 1));
    QTRY_VERIFY_WITH_TIMEOUT(w.algorithm() == "euclidean" &&
                                 w.parameterPanel()->parameters().number("cluster_tolerance") == 0.1,
                             30000);
    QTRY_VERIFY_WITH_TIMEOUT(w.currentSegmentation() && w.segmentCount() == 1, 30000);
    // The set is listed under its sweep name (not "default"), and Revert returns to it.
    const QString name = QString::fromStdString(view->analysis()->sets[1].name());
    QCOMPARE(w.parameterSetPicker()->combo()->currentText(), name);
    QVERIFY(w.findChild<QGroupBox*>("resultGroup")->title().contains(name));
    w.parameterPanel()->resetToDefaults();
    QVERIFY(w.parameterSetPicker()->modified());
    w.findChild<QPushButton*>("parameterSetRevertButton")->click();
    QCOMPARE(w.parameterPanel()->parameters().number("cluster_tolerance"), 0.1);
  }

  void reportsBadFolder() {
    ResultsView view;
    QString error;
    QVERIFY(!view.openFolder(QString::fromStdString(test::outputPath("results_view_scenes")), &error));
    QVERIFY2(error.contains("results.sqlite"), qPrintable(error));
    QVERIFY(!view.analysis());
  }
};

QTEST_MAIN(TestResultsView)
#include "tst_results_view.moc"
