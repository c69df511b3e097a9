#pragma once
// The Step parameters panel: the step counts of every kind; the kinds neither shown method uses
// are greyed out.
#include <QWidget>

namespace relievo::ui {

class Document;
class ParameterControls;

class StepsPanel : public QWidget {
    Q_OBJECT
public:
    StepsPanel(Document* doc, QWidget* parent = nullptr);

private:
    Document* doc_;
    ParameterControls* controls_;
};

}  // namespace relievo::ui
