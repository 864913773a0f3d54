#include "ui/relight/pattern_image.h"

#include <QCoreApplication>
#include <QImage>
#include <QImageReader>
#include <exception>
#include <utility>

#include "core/io/image_file.h"
#include "ui/image/tone_map.h"

namespace sp::ui {

namespace {

// The messages, translated in the context of the relighting view that shows them.
QString Tr(const char* text) { return QCoreApplication::translate("sp::ui::RelightView", text); }

}  // namespace

bool ReadPatternImage(const QString& path, int width, int height, core::Image* values,
                      QString* error) {
  QImage img;
  QString reason;  // the image reader's, when it fails
  try {
    if (path.endsWith(QStringLiteral(".exr"), Qt::CaseInsensitive)) {
      const core::ImageFile f = core::ReadImageFile(path.toStdString());
      ToneMapping drive;
      drive.srgb = false;
      img = ToQImage(f.pixels, f.width, f.height, drive);
    } else {
      QImageReader reader(path);
      img = reader.read();
      if (img.isNull()) reason = reader.errorString();
    }
  } catch (const std::exception& e) {
    if (error) *error = QString::fromStdString(e.what());
    return false;
  }
  if (img.isNull()) {
    if (error)
      *error = reason.isEmpty() ? Tr("Cannot read %1 as an image (PNG, JPEG, BMP or EXR).").arg(path)
                                : Tr("Cannot read %1 as an image (PNG, JPEG, BMP or EXR): %2.").arg(path, reason);
    return false;
  }
  const QImage scaled =
      img.convertToFormat(QImage::Format_RGB32)
          .scaled(width, height, Qt::IgnoreAspectRatio, Qt::SmoothTransformation);
  core::Image v(int64_t(width) * height, 3);
  for (int y = 0; y < height; ++y) {
    const auto* line = reinterpret_cast<const QRgb*>(scaled.constScanLine(y));
    for (int x = 0; x < width; ++x) {
      const int64_t q = int64_t(y) * width + x;
      v(q, 0) = qRed(line[x]) / 255.0;
      v(q, 1) = qGreen(line[x]) / 255.0;
      v(q, 2) = qBlue(line[x]) / 255.0;
    }
  }
  *values = std::move(v);
  return true;
}

}  // namespace sp::ui
