// relievo: the studio.
//   relievo [PROJECT.relievo | DEPTH]  opens a project, or an image as the depth map (none: the
//                                      demo scene)
//   relievo --grab OUT.png [PROJECT]   shows the window, renders one refined frame, saves a
//                                      screenshot of the whole window and exits
// Unsaved work is copied to the recovery folder ($RELIEVO_RECOVERY_DIR, else the application's
// data folder) every --autosave-interval seconds; after a crash the next start offers it back
// (--restore-recovery: without asking).
#include "core/image/ImageIO.hpp"
#include "ui/Autosave.hpp"
#include "ui/MainWindow.hpp"

#include <QApplication>
#include <QCommandLineParser>
#include <QFileInfo>
#include <QIcon>

#include <algorithm>
#include <cstdio>
#include <QSurfaceFormat>
#include <QTimer>

int main(int argc, char** argv) {
    // Before the QApplication exists: one GL format for every context, shared, so floating a
    // dock does not re-create the viewport's context.
    QSurfaceFormat format;
    format.setVersion(4, 5);
    format.setProfile(QSurfaceFormat::CoreProfile);
    format.setDepthBufferSize(24);
    format.setSwapInterval(0);
    QSurfaceFormat::setDefaultFormat(format);
    QCoreApplication::setAttribute(Qt::AA_ShareOpenGLContexts);
    QApplication::setHighDpiScaleFactorRoundingPolicy(Qt::HighDpiScaleFactorRoundingPolicy::PassThrough);

    QApplication app(argc, argv);
    QApplication::setApplicationName("Relievo");
    QApplication::setOrganizationName("Relievo");
    QApplication::setApplicationVersion("0.1.0");
    QApplication::setWindowIcon(QIcon(":/icons/relievo.svg"));

    QCommandLineParser parser;
    parser.setApplicationDescription("Relievo studio: relief-mapped photogrammetry models");
    parser.addHelpOption();
    parser.addVersionOption();
    QCommandLineOption grab("grab", "Save a screenshot of the window once a refined frame is shown, then exit.", "OUT.png");
    QCommandLineOption grabTimeout("grab-timeout", "With --grab: give up (exit 1) after this many seconds (default 120).",
                                   "SECONDS", "120");
    QCommandLineOption maxPixels("max-pixels",
                                 QString("Largest image to load, in pixels (default %1, at most %2).")
                                     .arg(relievo::defaultMaxImagePixels)
                                     .arg(relievo::largestMaxImagePixels),
                                 "N");
    QCommandLineOption resetLayout("reset-layout", "Start with the default panel layout.");
    QCommandLineOption autosaveInterval("autosave-interval",
                                        "Copy unsaved work to the recovery folder every SECONDS (default 120; 0: never). The "
                                        "folder is $RELIEVO_RECOVERY_DIR, else the application's data folder.",
                                        "SECONDS", "120");
    QCommandLineOption restoreRecovery("restore-recovery",
                                       "Restore the newest unsaved work left by a session that did not end cleanly, without asking.");
    parser.addOption(grab);
    parser.addOption(grabTimeout);
    parser.addOption(maxPixels);
    parser.addOption(resetLayout);
    parser.addOption(autosaveInterval);
    parser.addOption(restoreRecovery);
    parser.addPositionalArgument("project", "A .relievo project to open, or an image to open as the depth map.", "[PROJECT | DEPTH]");
    parser.process(app);

    // The pixel budget (docs/LIMITS.md): refusals tell how to raise it.
    relievo::setPixelBudget(relievo::defaultMaxImagePixels, "raise it with relievo --max-pixels N");
    if (parser.isSet(maxPixels)) {
        bool ok = false;
        const qulonglong n = parser.value(maxPixels).toULongLong(&ok);
        if (!ok || n < 1 || n > relievo::largestMaxImagePixels) {
            fprintf(stderr, "relievo: --max-pixels: expected a whole number from 1 to %llu, got '%s'\n",
                    static_cast<unsigned long long>(relievo::largestMaxImagePixels), qPrintable(parser.value(maxPixels)));
            return 2;
        }
        relievo::setPixelBudget(n, "raise it with a larger relievo --max-pixels");
    }
    bool intervalOk = false;
    const double autosaveSeconds = parser.value(autosaveInterval).toDouble(&intervalOk);
    if (!intervalOk || !(autosaveSeconds >= 0.0) || autosaveSeconds > 86400.0) {
        fprintf(stderr, "relievo: --autosave-interval: expected seconds in [0, 86400], got '%s'\n",
                qPrintable(parser.value(autosaveInterval)));
        return 2;
    }
    relievo::ui::MainWindow window;
    if (parser.isSet(resetLayout) || parser.isSet(grab)) window.resetLayout();
    const QStringList args = parser.positionalArguments();
    int timeoutMs = 120000;
    if (parser.isSet(grab)) {
        // Batch mode: no dialog ever, errors on stderr, exit 1 as soon as anything fails.
        window.setBatchMode(true);
        bool ok = false;
        const double seconds = parser.value(grabTimeout).toDouble(&ok);
        if (!ok || !(seconds > 0.0) || seconds > 86400.0) {
            fprintf(stderr, "relievo: --grab-timeout: expected seconds in (0, 86400], got '%s'\n",
                    qPrintable(parser.value(grabTimeout)));
            return 2;
        }
        timeoutMs = int(seconds * 1000.0);
    }
    // A batch run edits nothing: it neither autosaves nor asks about earlier sessions' work.
    if (!parser.isSet(grab) && autosaveSeconds > 0.0) window.startAutosave(std::max(1, int(autosaveSeconds * 1000.0)));
    window.show();
    bool restored = false;
    if (parser.isSet(restoreRecovery)) {
        restored = window.restoreRecovery();
        if (!restored && parser.isSet(grab)) return 1;
    } else {
        restored = window.offerRecovery();
    }
    if (!args.isEmpty()) {
        const QString& path = args.first();
        if (restored) {
            fprintf(stderr, "relievo: not opening '%s': the restored work is open instead\n", qPrintable(path));
        } else if (QFileInfo(path).suffix().compare("relievo", Qt::CaseInsensitive) == 0 || !QFileInfo(path).isFile()) {
            if (!window.openProject(path) && parser.isSet(grab)) return 1;
        } else {
            window.openImage(path);
        }
    }
    if (parser.isSet(grab)) window.grabWhenReadyAndQuit(QFileInfo(parser.value(grab)).absoluteFilePath(), timeoutMs);
    return app.exec();
}
