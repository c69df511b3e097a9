// The many-light shadow settings in project files (issue 13): lighting.shadow_method and
// lighting.light_cutoff round-trip, default to march / 0 when absent, and bad values are
// rejected with a message naming the file and the key.
#include "core/Error.hpp"
#include "core/project/Parameters.hpp"
#include "core/project/Project.hpp"

#include <QtTest>

#include <nlohmann/json.hpp>

using namespace relievo;

class ShadowSettings : public QObject {
    Q_OBJECT
private slots:
    void roundTrip() {
        QTemporaryDir dir;
        const std::string path = dir.filePath("p.relievo").toStdString();
        Project p;
        p.render.shadowMethod = ShadowMethod::Horizon;
        p.render.lightCutoff = 0.25;
        saveProjectFile(p, path);
        const Project q = loadProjectFile(path);
        QVERIFY(q.render.shadowMethod == ShadowMethod::Horizon);
        QCOMPARE(q.render.lightCutoff, 0.25);
        const auto json = nlohmann::json::parse(projectToJson(p, path));
        QCOMPARE(json["lighting"]["shadow_method"].get<std::string>(), std::string("horizon"));
        QCOMPARE(json["lighting"]["light_cutoff"].get<double>(), 0.25);
    }

    void defaultsWhenAbsent() {
        QTemporaryDir dir;
        const std::string path = dir.filePath("p.relievo").toStdString();
        auto json = nlohmann::json::parse(projectToJson(Project{}, path));
        json["lighting"].erase("shadow_method");
        json["lighting"].erase("light_cutoff");
        const Project q = projectFromJson(json.dump(), path);
        QVERIFY(q.render.shadowMethod == ShadowMethod::March);
        QCOMPARE(q.render.lightCutoff, 0.0);
    }

    void badValues() {
        QTemporaryDir dir;
        const std::string path = dir.filePath("bad.relievo").toStdString();
        for (const auto& [key, value] : {std::pair<const char*, nlohmann::json>{"shadow_method", "sideways"},
                                         {"light_cutoff", 1.5}, {"light_cutoff", -0.1}}) {
            auto json = nlohmann::json::parse(projectToJson(Project{}, path));
            json["lighting"][key] = value;
            try {
                projectFromJson(json.dump(), path);
                QFAIL(qPrintable(QString("accepted %1 = %2").arg(key, QString::fromStdString(value.dump()))));
            } catch (const Error& e) {
                const QString m = e.what();
                QVERIFY2(m.contains("bad.relievo") && m.contains(key), qPrintable(m));
            }
        }
    }
};

QTEST_APPLESS_MAIN(ShadowSettings)
#include "tst_shadow_settings.moc"
