#include "ui/FileDropEdit.hpp"

#include <QDragEnterEvent>
#include <QFileInfo>
#include <QMimeData>
#include <QSet>
#include <QToolTip>
#include <QUrl>

#include <OpenImageIO/imageio.h>

#include <string>

namespace relievo::ui {

QString imageFileFilter() {
    // "openexr:exr,sxr,mxr;tiff:tif,tiff,...;targa:tga,tpic;..." for every plugin, output-only
    // ones too: keep the formats OpenImageIO can read ("null" is a test format, not files).
    static const QString filter = [] {
        std::string extensions, readers;
        OIIO::getattribute("extension_list", extensions);
        OIIO::getattribute("input_format_list", readers);
        const QSet<QString> readable = [&] {
            const QStringList l = QString::fromStdString(readers).split(',', Qt::SkipEmptyParts);
            return QSet<QString>(l.begin(), l.end());
        }();
        QStringList patterns;
        for (const QString& entry : QString::fromStdString(extensions).split(';', Qt::SkipEmptyParts)) {
            const QString format = entry.section(':', 0, 0);
            if (format == QLatin1String("null") || (!readable.isEmpty() && !readable.contains(format))) continue;
            for (const QString& ext : entry.section(':', 1).split(',', Qt::SkipEmptyParts)) {
                const QString p = QStringLiteral("*.") + ext.toLower();
                if (!patterns.contains(p)) patterns << p;
            }
        }
        // The formats the studio is documented to read, should the plugin list be empty.
        for (const char* ext : {"png", "tif", "tiff", "exr", "hdr", "jpg", "jpeg", "tga"})
            if (const QString p = QStringLiteral("*.") + QLatin1String(ext); !patterns.contains(p)) patterns << p;
        return FileDropEdit::tr("Images (%1);;All files (*)").arg(patterns.join(' '));
    }();
    return filter;
}

FileDropEdit::FileDropEdit(QWidget* parent) : QLineEdit(parent) {
    setAcceptDrops(true);
    setReadOnly(true);
    setPlaceholderText(tr("drop an image here"));
}

FileDropEdit::DropCheck FileDropEdit::checkDrop(const QMimeData* mime, int maxFiles) {
    DropCheck c;
    if (!mime || !mime->hasUrls() || mime->urls().isEmpty()) {
        c.refusal = mime && !mime->text().trimmed().isEmpty() ? tr("Not taken: the drop held text, not a file. Drop an image file here.")
                                            : tr("Not taken: the drop held no file. Drop an image file here.");
        return c;
    }
    const QList<QUrl> urls = mime->urls();
    if (urls.size() > maxFiles) {
        c.refusal = maxFiles == 1 ? tr("Not taken: %n files were dropped; drop one file here.", "", int(urls.size()))
                                  : tr("Not taken: %n files were dropped; drop at most %1 here.", "", int(urls.size())).arg(maxFiles);
        return c;
    }
    for (const QUrl& url : urls) {
        if (!url.isValid() || url.isEmpty()) {
            c.refusal = tr("Not taken: the drop held an empty or invalid address, not a file.");
            break;
        }
        if (!url.isLocalFile()) {
            c.refusal = tr("Not taken: '%1' is not a file on this computer; save it to a folder, then drop the file.")
                            .arg(url.toDisplayString());
            break;
        }
        const QString path = url.toLocalFile();
        const QFileInfo info(path);
        if (path.isEmpty()) c.refusal = tr("Not taken: the drop named no file.");
        else if (info.isDir()) c.refusal = tr("Not taken: '%1' is a folder; drop an image file.").arg(path);
        else if (!info.exists()) c.refusal = tr("Not taken: '%1' does not exist.").arg(path);
        else if (!info.isFile()) c.refusal = tr("Not taken: '%1' is not a regular file.").arg(path);
        if (!c.refusal.isEmpty()) break;
        c.files << info.absoluteFilePath();
    }
    if (!c.refusal.isEmpty()) c.files.clear();
    return c;
}

void FileDropEdit::dragEnterEvent(QDragEnterEvent* e) {
    // Every drag is let in, so that a drop that brings no usable file says what is wrong with it
    // (rather than the cursor only refusing it).
    if (e->mimeData()) e->acceptProposedAction();
    else e->ignore();
}

void FileDropEdit::dropEvent(QDropEvent* e) {
    const DropCheck c = checkDrop(e->mimeData(), maxFiles_);
    refusal_ = c.refusal;
    if (!c.refusal.isEmpty()) {
        e->ignore();
        if (isVisible()) QToolTip::showText(mapToGlobal(QPoint(0, height())), c.refusal, this);
        emit dropRefused(c.refusal);
        return;
    }
    e->acceptProposedAction();
    if (c.files.size() == 1) emit fileDropped(c.files.front());
    emit filesDropped(c.files);
}

}  // namespace relievo::ui
