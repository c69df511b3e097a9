#pragma once
// Controls made from the parameter table (core/project/Parameters.hpp) and bound to the
// document: a control takes its range, step, decimals and unit from its parameter, shows the
// document's value, and edits it through Document::setParameter (the table's label names the
// undo step, its undo id merges a drag into one step), and has a tooltip. apply() refreshes
// only the controls whose parameters a change set names, so a panel does no work for edits
// that do not concern it.
#include "core/project/Parameters.hpp"

#include <QObject>
#include <QString>

#include <functional>
#include <initializer_list>
#include <vector>

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QSpinBox;
class QWidget;

namespace relievo::ui {

class Document;

// The table's label, translated.
QString parameterLabel(Param id);
// The controls' default tooltip: the label, and for numbers the control's range and unit
// (panels replace it where a sentence says more).
QString parameterToolTip(Param id);

class ParameterControls : public QObject {
    Q_OBJECT
public:
    ParameterControls(Document* doc, QWidget* owner);

    // `wrapDegrees`: shows the angle modulo 360 and wraps at the control's ends.
    QDoubleSpinBox* real(Param id, bool wrapDegrees = false);
    QSpinBox* integer(Param id);
    QCheckBox* check(Param id, const QString& text);
    // Items from the parameter's enum table, labelled with the table's (translated) labels.
    QComboBox* combo(Param id);

    // Runs `refresh` when one of `params` changes (and on refreshAll()).
    void onChange(std::initializer_list<Param> params, std::function<void()> refresh);
    void apply(const ChangeSet& changes);
    void refreshAll();

private:
    struct Entry {
        ParamSet params;
        std::function<void()> refresh;
    };
    Document* doc_;
    std::vector<Entry> entries_;
};

}  // namespace relievo::ui
