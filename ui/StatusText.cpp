#include "ui/StatusText.hpp"

#include "ui/Scheduler.hpp"

#include <QCoreApplication>
#include <QRegularExpression>

namespace relievo::ui {

namespace {
constexpr const char* context = "relievo::ui::StatusText";
}  // namespace

QString coneStatusText(const Scheduler& scheduler, Method shown, Method asked) {
    if (shown == asked || !methodUsesConeMap(asked)) return {};
    const ConeKind kind = methodNeedsRelaxedCones(asked) ? ConeKind::Relaxed : ConeKind::Conservative;
    const QString method = QString::fromUtf8(methodName(shown).data(), qsizetype(methodName(shown).size()));
    switch (scheduler.coneState(kind)) {
    case ProductState::Cancelled: return QCoreApplication::translate(context, "cone map cancelled — %1 shown").arg(method);
    case ProductState::Failed: {
        QString why = scheduler.failure(coneJob(kind));
        why = why.section('\n', 0, 0);  // the overlay has room for one line
        return QCoreApplication::translate(context, "cone map failed: %1 — %2 shown").arg(why, method);
    }
    default: return QCoreApplication::translate(context, "%1 until the cone map is ready").arg(method);
    }
}

QString horizonStatusText(const Scheduler& scheduler, bool shown) {
    switch (scheduler.state(JobKind::Horizon)) {
    case ProductState::NotNeeded: return {};
    case ProductState::Cancelled:
        return QCoreApplication::translate(context, "horizon map cancelled — ray-marched shadows");
    case ProductState::Failed: {
        const QString why = scheduler.failure(JobKind::Horizon).section('\n', 0, 0);
        return QCoreApplication::translate(context, "horizon map failed: %1 — ray-marched shadows").arg(why);
    }
    case ProductState::Ready:
        if (shown) return {};
        break;  // landed; the view takes it on its next paint
    case ProductState::Waiting:
    case ProductState::Running: break;
    }
    return QCoreApplication::translate(context, "ray-marched shadows until the horizon map is ready");
}

QString studioErrorText(const QString& coreMessage) {
    // core/image/DepthMap.cpp ends its refusals of colour and many-channel images with
    // "; choose one channel with --channel" / "; choose one with --channel".
    static const QRegularExpression channelHint(QStringLiteral("choose one(?: channel)? with --channel"));
    static const QRegularExpression depthHint(QStringLiteral("\\(use --depth, --relief or --demo\\)"));
    QString text = coreMessage;
    text.replace(channelHint, QCoreApplication::translate(context, "choose the channel that holds depth in the Model panel's Channel box"));
    text.replace(depthHint, QCoreApplication::translate(context, "(choose one in the Model panel, or use the demo wall)"));
    return text;
}

}  // namespace relievo::ui
