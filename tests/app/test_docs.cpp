// The documents against the program: every option of every command is in README.md's synopsis
// and in the man page, no synopsis names an option that is gone, and every command example in
// README.md and docs/USER_GUIDE.md runs, in order, in one directory, under the substitutions
// that the user guide's "Examples" paragraph states (sizes, device ids, the display).

#include <QDir>
#include <QFile>
#include <QProcess>
#include <QRegularExpression>

#include <cmath>

#include "core/io/image_file.h"
#include "tests/app/cli_run.h"
#include "tests/hw/hw_test_util.h"
#include "tests/test_main.h"

namespace {

QString SourceDir() { return QString::fromLocal8Bit(qgetenv("SP_SOURCE_DIR")); }

QString Read(const QString& path) {
  QFile f(path);
  if (!f.open(QIODevice::ReadOnly)) return {};
  return QString::fromUtf8(f.readAll());
}

using Run = sp::test::CliRun;

// symphoto-cli in `dir`, on the X server `display` (if given); stdout and stderr together in out.
Run Cli(const QStringList& args, const QString& dir = {}, const QString& display = {}) {
  return sp::test::RunCli(args, 900000, [&](QProcess& p) {
    if (!dir.isEmpty()) p.setWorkingDirectory(dir);
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    if (!display.isEmpty()) {
      env.insert("DISPLAY", display);
      env.remove("QT_QPA_PLATFORM");  // the projector window needs the X server
    }
    p.setProcessEnvironment(env);
    p.setProcessChannelMode(QProcess::MergedChannels);
  });
}

// The long options a command's --help lists (without --help).
QStringList HelpOptions(const QString& command) {
  const Run r = Cli({command, "--help"});
  QStringList options;
  static const QRegularExpression re(QStringLiteral("^\\s+(?:-\\w, )?(--[a-z][a-z0-9-]*)"));
  for (const QString& line : r.out.split('\n')) {
    const auto m = re.match(line);
    if (m.hasMatch() && m.captured(1) != "--help" && !options.contains(m.captured(1))) options << m.captured(1);
  }
  return options;
}

QStringList Commands() {
  const Run r = Cli({"--help"});
  QStringList commands;
  bool in = false;
  for (const QString& line : r.out.split('\n')) {
    if (line.startsWith("Subcommands:")) in = true;
    else if (in && line.startsWith("  ") && !line.trimmed().isEmpty()) commands << line.trimmed().split(' ').first();
  }
  return commands;
}

// Fenced code blocks of a Markdown file, each with the line its first line is on.
struct Block {
  int line = 0;
  QStringList lines;
};

QList<Block> FencedBlocks(const QString& text) {
  QList<Block> blocks;
  bool in = false;
  int n = 0;
  for (const QString& line : text.split('\n')) {
    ++n;
    if (line.startsWith("```")) {
      in = !in;
      if (in) blocks.append(Block{n + 1, {}});
      continue;
    }
    if (in) blocks.last().lines << line;
  }
  return blocks;
}

// README.md's synopsis of `command`: the lines from "symphoto-cli <command>" up to the next
// synopsis.
QString Synopsis(const QString& readme, const QString& command) {
  for (const Block& b : FencedBlocks(readme)) {
    if (!b.lines.join('\n').contains("[--")) continue;  // examples, not synopses
    QString text;
    bool in = false;
    for (const QString& line : b.lines) {
      if (line.startsWith("symphoto-cli ")) in = line.startsWith("symphoto-cli " + command + " ") ||
                                                line == "symphoto-cli " + command;
      if (in) text += line + "\n";
    }
    if (!text.isEmpty()) return text;
  }
  return {};
}

// The man page's section of `command`, with roff's \- as -.
QString ManSection(const QString& man, const QString& command) {
  QString roff = man;
  roff.replace("\\-", "-");
  const int start = roff.indexOf(".SS " + command + "\n");
  if (start < 0) return {};
  const int next = roff.indexOf(QRegularExpression("\\n\\.S[SH] "), start + 4);
  return roff.mid(start, next < 0 ? -1 : next - start);
}

// One example: a command line of a document, continuation lines joined.
struct Example {
  QString where;  // "docs/USER_GUIDE.md:190"
  QStringList argv;
};

QList<Example> Examples(const QString& name) {
  QList<Example> examples;
  for (const Block& b : FencedBlocks(Read(SourceDir() + "/" + name))) {
    for (int i = 0; i < b.lines.size(); ++i) {
      QString line = b.lines[i];
      const int at = b.line + i;
      while (line.endsWith('\\') && i + 1 < b.lines.size()) line = line.chopped(1) + " " + b.lines[++i];
      QStringList words = line.split(' ', Qt::SkipEmptyParts);
      Example e{name + ":" + QString::number(at), {}};
      if (!words.isEmpty() && words.first().startsWith("DISPLAY=")) words.removeFirst();
      if (words.isEmpty() || words.first() != "symphoto-cli" || line.contains("[--") || line.contains('|'))
        continue;
      words.removeFirst();
      e.argv = words;
      examples << e;
    }
  }
  return examples;
}

// The substitutions of the user guide's "Examples" paragraph: a ray image above 32x32 is run at
// 16x16 (a calibration's at 30x30, near the smallest its steps resolve); a named camera is the
// virtual lab's (virtual:plane), which brings its own projector, so its projector screen is
// dropped; the desktop is the test's own two-screen Xvfb.
QStringList Substituted(QStringList argv) {
  const bool calibrate = !argv.isEmpty() && argv.first() == "calibrate";
  bool device = false;
  for (int i = 0; i + 1 < argv.size(); ++i) {
    if (argv[i] == "--size") {
      const QStringList wh = argv[i + 1].split('x');
      if (wh.size() == 2 && wh[0].toInt() * wh[1].toInt() > 32 * 32) argv[i + 1] = calibrate ? "30x30" : "16x16";
    }
    if (argv[i] == "--camera" && !argv[i + 1].startsWith("screen:") && !argv[i + 1].startsWith("virtual:")) {
      argv[i + 1] = "virtual:plane";
      device = true;
    }
  }
  const int k = argv.indexOf("--projector-screen");
  if (device && k >= 0 && k + 1 < argv.size()) argv.remove(k, 2);
  return argv;
}

}  // namespace

class TestDocs : public QObject {
  Q_OBJECT
 private slots:
  void synopsesAndManPageListEveryOption() {
    const QString readme = Read(SourceDir() + "/README.md");
    const QString man = Read(SourceDir() + "/packaging/symphoto-cli.1.in");
    QVERIFY(!readme.isEmpty() && !man.isEmpty());
    const QStringList commands = Commands();
    QVERIFY2(commands.size() >= 7, qPrintable(commands.join(' ')));
    QStringList problems;
    for (const QString& command : commands) {
      const QStringList options = HelpOptions(command);
      const QString synopsis = Synopsis(readme, command);
      const QString section = ManSection(man, command);
      if (synopsis.isEmpty()) problems << "README.md has no synopsis of " + command;
      if (section.isEmpty()) problems << "the man page has no section .SS " + command;
      for (const QString& o : options) {
        const QRegularExpression word(QRegularExpression::escape(o) + "(?![a-z0-9-])");
        if (!synopsis.contains(word)) problems << "README.md's synopsis of " + command + " lacks " + o;
        if (!section.contains(word)) problems << "the man page's " + command + " section lacks " + o;
      }
      static const QRegularExpression named(QStringLiteral("--[a-z][a-z0-9-]*"));
      for (auto it = named.globalMatch(synopsis); it.hasNext();) {
        const QString o = it.next().captured(0);
        if (!options.contains(o))
          problems << "README.md's synopsis of " + command + " names " + o + ", which `" + command +
                          " --help` does not list";
      }
    }
    QVERIFY2(problems.isEmpty(), qPrintable(problems.join('\n')));
  }

  void everyExampleRuns() {
    const QString dir = QString::fromStdString(sp::test::ScratchDir("doc_examples"));
    QDir(dir).removeRecursively();
    QDir().mkpath(dir);
    sp::test::XvfbServer x;
    std::string why;
    if (!x.Start(&why)) SP_SKIP_UNLESS_CI(why);
    int ran = 0;
    for (const QString& doc : {QStringLiteral("README.md"), QStringLiteral("docs/USER_GUIDE.md")}) {
      for (const Example& e : Examples(doc)) {
        const QStringList argv = Substituted(e.argv);
        const Run r = Cli(argv, dir, QString::fromStdString(x.display()));
        qInfo("%s: symphoto-cli %s -> exit %d", qPrintable(e.where), qPrintable(argv.join(' ')), r.code);
        QVERIFY2(r.code == 0, qPrintable(e.where + ": symphoto-cli " + argv.join(' ') + " failed:\n" + r.out.right(3000)));
        // No documented example makes a tensor that its guard or its validation doubts.
        QVERIFY2(!r.out.contains("SUSPECT"), qPrintable(e.where + ": symphoto-cli " + argv.join(' ') +
                                                        " made a suspect tensor:\n" + r.out.right(3000)));
        ++ran;
      }
    }
    QVERIFY2(ran >= 12, qPrintable(QString("only %1 examples found").arg(ran)));
  }

  // The user guide's screen-grab acquisition gives the right tensor: the grab sees the projector's
  // screen pixel for pixel, so T is the identity and the tensor relit under a bar is the bar
  // (within 2%: the grab's rounding, 1/255). Its validation cannot be fooled by its repeats.
  void screenGrabExampleIsRight() {
    const QString dir = QString::fromStdString(sp::test::ScratchDir("doc_screen_grab"));
    QDir(dir).removeRecursively();
    QDir().mkpath(dir);
    sp::test::XvfbServer x;
    std::string why;
    if (!x.Start(&why)) SP_SKIP_UNLESS_CI(why);
    QStringList argv;
    for (const Example& e : Examples("docs/USER_GUIDE.md"))
      if (e.argv.contains("screen:1")) argv = e.argv;
    QVERIFY2(!argv.isEmpty(), "the user guide has no screen-grab example");
    const Run r = Cli(argv + QStringList{"--tensor", "grab.h5"}, dir, QString::fromStdString(x.display()));
    QVERIFY2(r.code == 0, qPrintable(r.out.right(3000)));
    QVERIFY2(r.out.contains("camera noise: a screen grab's (quantisation only)"), qPrintable(r.out.right(3000)));
    QVERIFY2(r.out.contains("the measurement repeats exactly"), qPrintable(r.out.right(3000)));
    QVERIFY2(!r.out.contains("SUSPECT") && !r.out.contains("saturated"), qPrintable(r.out.right(3000)));
    const int k = argv.indexOf("--size");
    QVERIFY(k >= 0);
    QCOMPARE(Cli({"make-pattern", "--kind", "bar", "--size", argv[k + 1], "--out", "bar.exr"}, dir).code, 0);
    const Run relit = Cli({"relight", "--tensor", "grab.h5", "--pattern", "bar.exr", "--out", "relit.exr"}, dir);
    QVERIFY2(relit.code == 0, qPrintable(relit.out));
    const sp::core::ImageFile bar = sp::core::ReadImageFile((dir + "/bar.exr").toStdString());
    const sp::core::ImageFile out = sp::core::ReadImageFile((dir + "/relit.exr").toStdString());
    QCOMPARE(out.width, bar.width);
    QCOMPARE(out.height, bar.height);
    double err = 0, norm = 0;
    for (Eigen::Index i = 0; i < out.pixels.rows(); ++i)
      for (Eigen::Index c = 0; c < out.pixels.cols(); ++c) {
        const double want = bar.pixels(i, bar.pixels.cols() == 1 ? 0 : c);
        err += (out.pixels(i, c) - want) * (out.pixels(i, c) - want);
        norm += want * want;
      }
    const double rel = std::sqrt(err / norm);
    qInfo("relit under a bar: %.4f%% off the bar over %lld values", 100 * rel, static_cast<long long>(out.pixels.size()));
    QVERIFY2(rel < 0.02, qPrintable(QString::number(rel)));
  }
};

SP_TEST_MAIN(TestDocs)
#include "test_docs.moc"
