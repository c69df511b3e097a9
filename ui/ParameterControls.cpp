#include "ui/ParameterControls.hpp"

#include "ui/Document.hpp"

#include <QCheckBox>
#include <QComboBox>
#include <QCoreApplication>
#include <QDoubleSpinBox>
#include <QSignalBlocker>
#include <QSpinBox>
#include <QWidget>

#include <cmath>

namespace relievo::ui {

QString parameterLabel(Param id) { return QCoreApplication::translate("relievo::Parameters", parameter(id).label); }

QString parameterToolTip(Param id) {
    const Parameter& p = parameter(id);
    if (p.kind != ParamKind::Int && p.kind != ParamKind::Real) return parameterLabel(id);
    const QString unit = QString::fromUtf8(p.suffix).trimmed();
    return QCoreApplication::translate("relievo::Parameters", "%1: %2 to %3%4")
        .arg(parameterLabel(id))
        .arg(p.uiMin, 0, 'g', 6)
        .arg(p.uiMax, 0, 'g', 6)
        .arg(unit.isEmpty() ? QString() : QStringLiteral(" ") + unit);
}

ParameterControls::ParameterControls(Document* doc, QWidget* owner) : QObject(owner), doc_(doc) {
    connect(doc_, &Document::changed, this, &ParameterControls::apply);
}

QDoubleSpinBox* ParameterControls::real(Param id, bool wrapDegrees) {
    const Parameter& prm = parameter(id);
    auto* s = new QDoubleSpinBox;
    s->setRange(prm.uiMin, prm.uiMax);
    s->setSingleStep(prm.uiStep);
    s->setDecimals(prm.decimals);
    s->setSuffix(QString::fromUtf8(prm.suffix));
    s->setKeyboardTracking(false);
    s->setWrapping(wrapDegrees);
    s->setToolTip(parameterToolTip(id));
    connect(s, &QDoubleSpinBox::valueChanged, this, [this, id](double v) { doc_->setParameter(id, v); });
    onChange({id}, [this, s, &prm, wrapDegrees] {
        const QSignalBlocker block(s);
        const double v = prm.get(doc_->project());
        s->setValue(wrapDegrees ? std::remainder(v, 360.0) : v);
    });
    return s;
}

QSpinBox* ParameterControls::integer(Param id) {
    const Parameter& prm = parameter(id);
    auto* s = new QSpinBox;
    s->setRange(int(prm.uiMin), int(prm.uiMax));
    s->setSuffix(QString::fromUtf8(prm.suffix));
    s->setKeyboardTracking(false);
    s->setToolTip(parameterToolTip(id));
    connect(s, &QSpinBox::valueChanged, this, [this, id](int v) { doc_->setParameter(id, v); });
    onChange({id}, [this, s, &prm] {
        const QSignalBlocker block(s);
        s->setValue(int(std::lround(prm.get(doc_->project()))));
    });
    return s;
}

QCheckBox* ParameterControls::check(Param id, const QString& text) {
    const Parameter& prm = parameter(id);
    auto* c = new QCheckBox(text);
    c->setToolTip(parameterToolTip(id));
    connect(c, &QCheckBox::toggled, this, [this, id](bool on) { doc_->setParameter(id, on ? 1.0 : 0.0); });
    onChange({id}, [this, c, &prm] {
        const QSignalBlocker block(c);
        c->setChecked(prm.get(doc_->project()) != 0.0);
    });
    return c;
}

QComboBox* ParameterControls::combo(Param id) {
    const Parameter& prm = parameter(id);
    auto* c = new QComboBox;
    c->setToolTip(parameterToolTip(id));
    for (const EnumChoice& e : prm.choices->choices)
        c->addItem(QCoreApplication::translate("relievo::Parameters", e.label), e.value);
    connect(c, &QComboBox::currentIndexChanged, this, [this, c, id](int i) {
        const Parameter& p = parameter(id);
        const double v = c->itemData(i).toInt();
        doc_->edit(QStringLiteral("%1: %2").arg(parameterLabel(id), c->itemText(i)), [&](Project& q) { p.set(q, v); }, p.undo);
    });
    onChange({id}, [this, c, &prm] {
        const QSignalBlocker block(c);
        c->setCurrentIndex(c->findData(int(prm.get(doc_->project()))));
    });
    return c;
}

void ParameterControls::onChange(std::initializer_list<Param> params, std::function<void()> refresh) {
    Entry e;
    for (Param p : params) e.params.set(std::size_t(p));
    e.refresh = std::move(refresh);
    entries_.push_back(std::move(e));
}

void ParameterControls::apply(const ChangeSet& changes) {
    for (const Entry& e : entries_)
        if ((e.params & changes.params).any()) e.refresh();
}

void ParameterControls::refreshAll() {
    for (const Entry& e : entries_) e.refresh();
}

}  // namespace relievo::ui
