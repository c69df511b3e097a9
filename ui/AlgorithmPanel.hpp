#pragma once
// The Algorithm panel: method, self-shadows, display mode, split view, exposure, tone curve.
#include <QWidget>

namespace relievo::ui {

class Document;
class ParameterControls;

class AlgorithmPanel : public QWidget {
    Q_OBJECT
public:
    AlgorithmPanel(Document* doc, QWidget* parent = nullptr);

private:
    Document* doc_;
    ParameterControls* controls_;
};

}  // namespace relievo::ui
