// The studio's layout at 1280×720 under a real X server (xvfb-run, xcb): every control of every
// dock can be scrolled to and is not covered; the window and the docks keep their sizes when
// text changes; the probe preview is 2:1 with per-light dots; the shortcuts are explicit; every
// control explains itself in a tooltip.
#include "core/image/ImageIO.hpp"
#include "core/relief/DemoScene.hpp"
#include "ui/Document.hpp"
#include "ui/JobManager.hpp"
#include "ui/MainWindow.hpp"
#include "ui/ProbePreview.hpp"
#include "ui/Viewport.hpp"

#include <QAbstractButton>
#include <QAbstractSpinBox>
#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDockWidget>
#include <QLabel>
#include <QLineEdit>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QProgressBar>
#include <QPushButton>
#include <QScreen>
#include <QScrollArea>
#include <QSlider>
#include <QSpinBox>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QTemporaryDir>
#include <QtTest>

#include <cmath>
#include <numbers>

using namespace relievo;
using namespace relievo::ui;

namespace {

const char* const dockNames[] = {"modelDock", "probeDock", "algorithmDock", "stepsDock", "jobsDock"};

bool isControl(const QWidget* w) {
    return qobject_cast<const QAbstractButton*>(w) || qobject_cast<const QComboBox*>(w) || qobject_cast<const QAbstractSpinBox*>(w) ||
           qobject_cast<const QSlider*>(w) || qobject_cast<const QLineEdit*>(w);
}
// What a person looks at or works: controls, text, pictures, progress.
bool isItem(const QWidget* w) {
    return isControl(w) || qobject_cast<const QLabel*>(w) || qobject_cast<const QProgressBar*>(w) ||
           qobject_cast<const ProbePreview*>(w);
}
// Items shown in `panel`, leaving out the parts of composite ones (a spin box's line edit).
QList<QWidget*> itemsOf(QWidget* panel) {
    QList<QWidget*> out;
    for (QWidget* w : panel->findChildren<QWidget*>()) {
        if (!isItem(w) || !w->isVisibleTo(panel)) continue;
        bool part = false;
        for (QWidget* p = w->parentWidget(); p && p != panel; p = p->parentWidget()) part |= isItem(p);
        if (!part) out << w;
    }
    return out;
}
QString describe(const QWidget* w) {
    QString text;
    if (auto* b = qobject_cast<const QAbstractButton*>(w)) text = b->text();
    else if (auto* l = qobject_cast<const QLabel*>(w)) text = l->text().left(40);
    return QStringLiteral("%1 '%2' (%3)").arg(QString::fromLatin1(w->metaObject()->className()), text, w->objectName());
}
QRect rectIn(const QWidget* w, const QWidget* ancestor) { return QRect(w->mapTo(ancestor, QPoint(0, 0)), w->size()); }

// The direction whose preview coordinates are (u, v): the inverse of ProbePreview's mapping.
glm::dvec3 directionAt(double u, double v) {
    const double phi = (u - 0.5) * 2.0 * std::numbers::pi, theta = v * std::numbers::pi;
    return {-std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

}  // namespace

class Layout : public QObject {
    Q_OBJECT
    std::unique_ptr<MainWindow> w;
    QTemporaryDir tmp;

    QDockWidget* dock(const char* name) { return w->findChild<QDockWidget*>(name); }
    QScrollArea* scrollOf(QDockWidget* d) { return qobject_cast<QScrollArea*>(d->widget()); }
    void waitIdle() { QTRY_VERIFY_WITH_TIMEOUT(w->modelReady() && !w->jobs()->busy(), 60000); }
    void turns(int n = 5) {
        for (int i = 0; i < n; ++i) QTest::qWait(50);
    }
    QMap<QString, int> dockWidths() {
        QMap<QString, int> out;
        for (const char* n : dockNames)
            if (dock(n)->isVisible()) out[n] = dock(n)->width();
        return out;
    }
    void useDemoSky(bool on) {
        w->document()->edit("sky", [on](Project& p) {
            p.probe = ProbeInputs{};
            p.probe.demoSky = on;
            p.probe.lightCount = 16;
            p.render.lighting = on ? LightingMode::LightSet : LightingMode::PointLight;
        });
        waitIdle();
    }

private slots:
    void initTestCase() {
        QStandardPaths::setTestModeEnabled(true);
        QSettings().clear();
        w = std::make_unique<MainWindow>();
        w->setBatchMode(true);  // no dialog may stop the test
        w->resize(1280, 720);
        w->show();
        QVERIFY(QTest::qWaitForWindowExposed(w.get()));
        waitIdle();
    }
    void init() {
        w->newProject();
        w->resetLayout();
        waitIdle();
        turns();
    }
    void cleanupTestCase() { w.reset(); }

    // Nothing the studio does by itself resizes its window or its docks: not the first frames,
    // not jobs coming and going, not new text in the panels and the status bar.
    void windowAndDocksKeepTheirSize() {
        QCOMPARE(w->size(), QSize(1280, 720));
        const QMap<QString, int> widths = dockWidths();
        QVERIFY(widths.size() >= 4);
        turns(10);
        QCOMPARE(w->size(), QSize(1280, 720));

        dock("probeDock")->raise();
        useDemoSky(true);  // the Jobs panel fills and empties, the probe's notes appear
        turns();
        auto* info = dock("probeDock")->findChild<QLabel*>("probeInfo");
        QVERIFY(info);
        QVERIFY2(!info->text().isEmpty(), "the environment's notes are shown");
        QCOMPARE(w->size(), QSize(1280, 720));
        auto* readout = dock("probeDock")->findChild<QLabel*>("probeReadout");
        readout->setText(QString("pixel (1023, 511): ").repeated(8));  // a long readout wraps
        turns();
        QCOMPARE(w->size(), QSize(1280, 720));

        // A model at a long path: the Model panel, the title and the status bar all name it.
        const QString dir = tmp.filePath(QString("a-folder-with-a-rather-long-name-%1/").repeated(4).arg(1));
        QVERIFY(QDir().mkpath(dir));
        const QString depth = dir + "depth-map-with-a-long-descriptive-file-name-for-testing.png";
        writeImage(depth.toStdString(), makeDemoScene(64).depth, {PixelFormat::UInt16, {}});
        w->openImage(depth);
        QTRY_VERIFY_WITH_TIMEOUT(!w->document()->project().model.demo, 30000);
        waitIdle();
        dock("modelDock")->raise();
        turns();
        QCOMPARE(w->size(), QSize(1280, 720));
        QCOMPARE(dockWidths(), widths);
        useDemoSky(false);
    }

    // Every item of every dock can be scrolled into its dock's view, lies inside its parent, and
    // no other item covers any part of it; wrapped text gets the height it needs.
    void everyControlIsReachableAndUncovered_data() {
        QTest::addColumn<QSize>("size");
        QTest::addRow("1280x720") << QSize(1280, 720);
        QTest::addRow("default 1400x900") << QSize(1400, 900);
    }
    void everyControlIsReachableAndUncovered() {
        QFETCH(QSize, size);
        w->resize(size);
        QTRY_COMPARE(w->size(), size);
        useDemoSky(true);  // the preview and its notes are shown
        for (const char* name : dockNames) {
            QDockWidget* d = dock(name);
            d->raise();
            QTRY_VERIFY(d->isVisible() && !d->visibleRegion().isEmpty());
            turns(2);  // the raised panel's layout settles
            QScrollArea* scroll = scrollOf(d);
            QVERIFY2(scroll, qPrintable(QString("%1's panel is in a scroll area").arg(name)));
            QVERIFY(scroll->widgetResizable());
            QWidget* panel = scroll->widget();
            const QList<QWidget*> items = itemsOf(panel);
            QVERIFY(!items.isEmpty());
            for (QWidget* c : items) {
                const QString what = QString("%1: %2").arg(name, describe(c));
                scroll->ensureWidgetVisible(c, 0, 0);
                QCoreApplication::processEvents();
                const QRect inView = rectIn(c, scroll->viewport());
                QVERIFY2(!c->visibleRegion().isEmpty(), qPrintable(what + " is not visible"));
                QVERIFY2(scroll->viewport()->rect().contains(inView),
                         qPrintable(QString("%1 at %2,%3 %4x%5 does not fit the dock's view %6x%7")
                                        .arg(what)
                                        .arg(inView.x()).arg(inView.y()).arg(inView.width()).arg(inView.height())
                                        .arg(scroll->viewport()->width()).arg(scroll->viewport()->height())));
                QVERIFY2(c->parentWidget()->rect().contains(c->geometry()), qPrintable(what + " sticks out of its parent"));
                if (auto* l = qobject_cast<QLabel*>(c); l && l->wordWrap() && !l->text().isEmpty())
                    QVERIFY2(l->height() >= l->heightForWidth(l->width()), qPrintable(what + " is cut off"));
            }
            for (int i = 0; i < items.size(); ++i)
                for (int j = i + 1; j < items.size(); ++j) {
                    const QRect a = rectIn(items[i], panel), b = rectIn(items[j], panel);
                    QVERIFY2(!a.intersects(b), qPrintable(QString("%1: %2 and %3 overlap").arg(name, describe(items[i]), describe(items[j]))));
                }
        }
        useDemoSky(false);
        w->resize(1280, 720);
        QTRY_COMPARE(w->size(), QSize(1280, 720));
    }

    // A window saved on a larger screen comes back fitted to this one's available area.
    void savedGeometryFitsTheScreen() {
        const QRect available = w->screen()->availableGeometry();
        {
            MainWindow big;
            big.setBatchMode(true);
            big.setGeometry(QRect(available.topLeft() + QPoint(200, 100), available.size() * 2));
            QSettings().setValue("window/geometry", big.saveGeometry());
        }
        MainWindow next;
        next.setBatchMode(true);
        QVERIFY2(available.contains(next.geometry()), qPrintable(QString("%1x%2 at %3,%4 on a %5x%6 screen")
                                                                     .arg(next.width()).arg(next.height())
                                                                     .arg(next.x()).arg(next.y())
                                                                     .arg(available.width()).arg(available.height())));
        next.show();
        QVERIFY(QTest::qWaitForWindowExposed(&next));
        QVERIFY(available.contains(next.frameGeometry()));
        QSettings().remove("window/geometry");
        QTRY_VERIFY_WITH_TIMEOUT(next.modelReady() && !next.jobs()->busy(), 60000);
    }

    // The preview fills the panel's width at exactly 2:1 and marks each light, the strongest
    // one largest.
    void probePreviewIsTwoToOne() {
        dock("probeDock")->raise();
        useDemoSky(true);
        auto* preview = dock("probeDock")->findChild<ProbePreview*>();
        QVERIFY(preview);
        QTRY_VERIFY(preview->isVisible());
        // Once the panel's layout has settled (a busy machine may take a moment), the preview's
        // height follows its width: the picture spans the whole width.
        QTRY_VERIFY2(preview->imageRect().width() >= preview->contentsRect().width() - 1,
                     qPrintable(QString("picture %1x%2 in a preview of %3x%4")
                                    .arg(preview->imageRect().width()).arg(preview->imageRect().height())
                                    .arg(preview->contentsRect().width()).arg(preview->contentsRect().height())));
        const QRect r = preview->imageRect();
        QVERIFY(r.height() > 40);
        QVERIFY2(std::fabs(double(r.width()) / r.height() - 2.0) < 0.04, qPrintable(QString("%1x%2").arg(r.width()).arg(r.height())));
        const std::vector<ProbePreview::Dot> dots = preview->dots();
        QCOMPARE(int(dots.size()), 16);
        for (const auto& d : dots) {
            QVERIFY(r.adjusted(-1, -1, 1, 1).contains(d.centre.toPoint()));
            QVERIFY(d.radius <= dots.back().radius);
        }
        QCOMPARE(dots.back().relativePower, 1.0);
        useDemoSky(false);
    }

    // Dots in the preview's own pixels, sized and coloured by power, at any size.
    void lightDotsFollowThePreview() {
        auto probe = std::make_shared<Image>(64, 32, 3, 0.0f);
        QImage shown(256, 128, QImage::Format_RGB32);
        shown.fill(Qt::black);
        auto lights = std::make_shared<LightSet>();
        lights->lights.push_back({directionAt(0.75, 0.5), glm::dvec3(1.0)});
        lights->lights.push_back({directionAt(0.25, 0.25), glm::dvec3(200.0)});  // the sun
        ProbePreview preview;
        preview.setFrameShape(QFrame::NoFrame);
        preview.setProbe(probe, shown, lights);
        std::map<int, double> sunRadius;
        for (const int width : {300, 600}) {
            preview.resize(width, preview.heightForWidth(width));
            QCOMPARE(preview.height(), width / 2);
            const QRect r = preview.imageRect();
            QCOMPARE(r, QRect(0, 0, width, width / 2));
            const auto dots = preview.dots();
            QCOMPARE(int(dots.size()), 2);
            const auto& weak = dots[0];
            const auto& sun = dots[1];
            QVERIFY(std::hypot(sun.centre.x() - 0.25 * width, sun.centre.y() - 0.25 * width / 2) < 1.0);
            QVERIFY(std::hypot(weak.centre.x() - 0.75 * width, weak.centre.y() - 0.5 * width / 2) < 1.0);
            QVERIFY(sun.radius > 1.5 * weak.radius);
            QVERIFY(sun.colour.lightness() > weak.colour.lightness() + 40);
            sunRadius[width] = sun.radius;
            // Drawn where dots() says, in its colour.
            const QImage img = preview.grab().toImage();
            const QColor atSun = img.pixelColor(sun.centre.toPoint()), atWeak = img.pixelColor(weak.centre.toPoint());
            QVERIFY(std::abs(atSun.red() - sun.colour.red()) < 8 && std::abs(atSun.green() - sun.colour.green()) < 8);
            QVERIFY(std::abs(atWeak.red() - weak.colour.red()) < 8 && std::abs(atWeak.green() - weak.colour.green()) < 8);
            QCOMPARE(img.pixelColor(width / 2, width / 8), QColor(Qt::black));  // between them: the picture
        }
        QVERIFY2(sunRadius[600] > 1.8 * sunRadius[300], "the dots scale with the preview");
    }

    void shortcutsAreExplicit() {
        auto action = [&](const char* name) {
            auto* a = w->findChild<QAction*>(name);
            if (!a) qWarning("no action %s", name);
            return a;
        };
        for (const char* n : {"actionNew", "actionOpen", "actionSave", "actionSaveAs", "actionUndo", "actionRedo", "actionFrameModel",
                              "actionLightMode", "actionQuit"})
            QVERIFY(action(n));
        QCOMPARE(action("actionSaveAs")->shortcut(), QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_S));
        QCOMPARE(action("actionSave")->shortcut(), QKeySequence(Qt::CTRL | Qt::Key_S));
        QCOMPARE(action("actionOpen")->shortcut(), QKeySequence(Qt::CTRL | Qt::Key_O));
        QCOMPARE(action("actionNew")->shortcut(), QKeySequence(Qt::CTRL | Qt::Key_N));
        QCOMPARE(action("actionUndo")->shortcut(), QKeySequence(Qt::CTRL | Qt::Key_Z));
        QVERIFY(action("actionRedo")->shortcuts().contains(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z)));
        QCOMPARE(action("actionFrameModel")->shortcut(), QKeySequence(Qt::Key_F));
        QCOMPARE(action("actionLightMode")->shortcut(), QKeySequence(Qt::Key_L));
        // In the View menu, which shows their keys.
        QMenu* view = nullptr;
        for (QAction* m : w->menuBar()->actions())
            if (m->menu() && m->text().remove('&') == "View") view = m->menu();
        QVERIFY(view);
        QVERIFY(view->actions().contains(action("actionFrameModel")));
        QVERIFY(view->actions().contains(action("actionLightMode")));
    }

    // F frames the model and L toggles light mode with the focus in a panel; a letter typed in
    // a number field stays there.
    void viewKeysWorkFromADock() {
        w->activateWindow();
        QVERIFY(QTest::qWaitForWindowActive(w.get()));
        Document* doc = w->document();
        auto offCentre = [&] {
            doc->edit("pan", [](Project& p) {
                p.render.camera.panX = 0.3;
                p.render.camera.panY = -0.2;
                p.render.camera.distance = 7.0;
            });
        };
        offCentre();
        QPushButton* reset = nullptr;
        for (QPushButton* b : dock("stepsDock")->findChildren<QPushButton*>())
            if (b->text().contains("defaults")) reset = b;
        QVERIFY(reset);
        reset->setFocus();
        QTRY_VERIFY(reset->hasFocus());
        QTest::keyClick(reset, Qt::Key_F);
        QCOMPARE(doc->project().render.camera.panX, 0.0);
        QCOMPARE(doc->project().render.camera.panY, 0.0);
        QVERIFY(doc->project().render.camera.distance != 7.0);

        QVERIFY(!w->viewport()->lightMode());
        QTest::keyClick(reset, Qt::Key_L);
        QVERIFY(w->viewport()->lightMode());
        QTest::keyClick(reset, Qt::Key_L);
        QVERIFY(!w->viewport()->lightMode());

        offCentre();
        auto* spin = dock("stepsDock")->findChild<QSpinBox*>();
        spin->setFocus();
        QTRY_VERIFY(spin->hasFocus());
        QTest::keyClick(spin, Qt::Key_F);
        QCOMPARE(doc->project().render.camera.panX, 0.3);
    }

    // Every control of every dock says what it does.
    void everyControlHasATooltip() {
        QStringList missing;
        for (const char* name : dockNames) {
            QWidget* panel = scrollOf(dock(name))->widget();
            for (QWidget* c : itemsOf(panel)) {
                if (!isControl(c) || !c->toolTip().isEmpty()) continue;
                missing << QString("%1: %2").arg(name, describe(c));
            }
        }
        QVERIFY2(missing.isEmpty(), qPrintable("without a tooltip:\n  " + missing.join("\n  ")));
    }
};

int main(int argc, char** argv) {
    QSurfaceFormat format;
    format.setVersion(4, 5);
    format.setProfile(QSurfaceFormat::CoreProfile);
    format.setDepthBufferSize(24);
    QSurfaceFormat::setDefaultFormat(format);
    QCoreApplication::setAttribute(Qt::AA_ShareOpenGLContexts);
    QTemporaryDir cache;
    qputenv("XDG_CACHE_HOME", cache.path().toLocal8Bit());
    QApplication app(argc, argv);
    QApplication::setOrganizationName("RelievoTests");
    QApplication::setApplicationName("tst_layout");
    Layout test;
    return QTest::qExec(&test, argc, argv);
}

#include "tst_layout.moc"
