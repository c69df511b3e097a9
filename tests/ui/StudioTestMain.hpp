#pragma once
// The main() of a studio test: a GL 4.5 core default format with a depth buffer, shared GL
// contexts, an application whose settings live under the test's own name, then the suite.
#include <QApplication>
#include <QSurfaceFormat>
#include <QtTest>

namespace relievo::testing {

template <class Test>
int studioTestMain(int argc, char** argv, const char* applicationName) {
    QSurfaceFormat fmt;
    fmt.setVersion(4, 5);
    fmt.setProfile(QSurfaceFormat::CoreProfile);
    fmt.setDepthBufferSize(24);
    QSurfaceFormat::setDefaultFormat(fmt);
    QCoreApplication::setAttribute(Qt::AA_ShareOpenGLContexts);
    QApplication app(argc, argv);
    app.setOrganizationName("RelievoTests");
    app.setApplicationName(applicationName);
    Test t;
    return QTest::qExec(&t, argc, argv);
}

}  // namespace relievo::testing
