#pragma once
// A read-only path field that accepts dropped local files (one, or as many as setMaxFiles()
// allows: the depth field takes a depth map with its colour map). Any other drop (no file, a
// web address, a folder, a file that is not there, too many files) is refused with a message
// saying why: shown at the field and sent as dropRefused(); it never crashes.
#include <QLineEdit>
#include <QStringList>

#include <algorithm>

class QMimeData;

namespace relievo::ui {

// The file dialogs' filter for images: every extension OpenImageIO reads, then "All files".
QString imageFileFilter();

class FileDropEdit : public QLineEdit {
    Q_OBJECT
public:
    explicit FileDropEdit(QWidget* parent = nullptr);

    void setMaxFiles(int n) { maxFiles_ = std::max(1, n); }
    int maxFiles() const { return maxFiles_; }
    // Why the last drop was refused; empty after a drop that was taken.
    const QString& refusal() const { return refusal_; }

    // What a drop brings: its local files (at most `maxFiles`), or, when it is refused, why.
    struct DropCheck {
        QStringList files;
        QString refusal;  // empty: the drop is taken
    };
    static DropCheck checkDrop(const QMimeData* mime, int maxFiles);

signals:
    void fileDropped(const QString& path);        // a drop of one file
    void filesDropped(const QStringList& paths);  // every drop taken (1..maxFiles files, in order)
    void dropRefused(const QString& message);

protected:
    void dragEnterEvent(QDragEnterEvent* e) override;
    void dropEvent(QDropEvent* e) override;

private:
    int maxFiles_ = 1;
    QString refusal_;
};

}  // namespace relievo::ui
