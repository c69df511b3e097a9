#pragma once
// A read-only path field that accepts one dropped local file.
#include <QLineEdit>

namespace relievo::ui {

class FileDropEdit : public QLineEdit {
    Q_OBJECT
public:
    explicit FileDropEdit(QWidget* parent = nullptr);
signals:
    void fileDropped(const QString& path);

protected:
    void dragEnterEvent(QDragEnterEvent* e) override;
    void dropEvent(QDropEvent* e) override;
};

}  // namespace relievo::ui
