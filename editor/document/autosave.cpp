#include "document/autosave.h"

#include <QCoreApplication>
#include <QStandardPaths>
#include <QtConcurrent/QtConcurrentRun>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include <unistd.h>

#include "aspect/util/atomic_file.h"

namespace aspect::editor {
namespace {

namespace fs = std::filesystem;
constexpr char kNoteFile[] = "autosave.json";
constexpr char kManifestName[] = "autosave.aspect";

std::optional<Autosave> readNote(const fs::path& folder) {
  std::ifstream in(folder / kNoteFile);
  if (!in) return std::nullopt;
  std::stringstream text;
  text << in.rdbuf();
  const nlohmann::json note = nlohmann::json::parse(text.str(), nullptr, false);
  if (!note.is_object() || !note.contains("original") || !note.contains("saved_at") ||
      !note["original"].is_string() || !note["saved_at"].is_string())
    return std::nullopt;
  Autosave a;
  a.folder = folder;
  a.manifest = folder / kManifestName;
  a.original = note["original"].get<std::string>();
  a.savedAt = QDateTime::fromString(QString::fromStdString(note["saved_at"].get<std::string>()),
                                    Qt::ISODate);
  if (!fs::exists(a.manifest)) return std::nullopt;
  return a;
}

}  // namespace

fs::path defaultAutosaveRoot() {
  return fs::path(QStandardPaths::writableLocation(QStandardPaths::AppDataLocation).toStdString()) /
         "autosave";
}

std::vector<OrphanedAutosave> findOrphanedAutosaves(const fs::path& root) {
  std::vector<OrphanedAutosave> found;
  std::error_code ec;
  for (const fs::directory_entry& entry : fs::directory_iterator(root, ec)) {
    if (!entry.is_directory()) continue;
    std::optional<Autosave> a = readNote(entry.path());
    if (!a) continue;
    auto lock = project::ProjectLock::acquire(a->manifest, project::ProjectLock::Mode::Exclusive,
                                              std::chrono::milliseconds(0), "aspect-editor");
    if (!lock) continue;  // its editor is still running
    found.push_back({std::move(*a), std::move(*lock)});
  }
  std::sort(found.begin(), found.end(), [](const OrphanedAutosave& x, const OrphanedAutosave& y) {
    return x.autosave.savedAt > y.autosave.savedAt;
  });
  return found;
}

void discardAutosave(const Autosave& autosave) {
  std::error_code ec;
  fs::remove_all(autosave.folder, ec);
}

Autosaver::Autosaver(ProjectDocument& document, const fs::path& root, int intervalSeconds)
    : document_(document) {
  // One folder per session: the process and the time make it unique.
  folder_ = root / ("session-" + std::to_string(::getpid()) + "-" +
                    std::to_string(QDateTime::currentMSecsSinceEpoch()));
  manifest_ = folder_ / kManifestName;
  savedRevision_ = document_.isModified() ? ~uint64_t(0) : document_.editRevision();
  timer_.setInterval(std::max(1, intervalSeconds) * 1000);
  connect(&timer_, &QTimer::timeout, this, &Autosaver::tick);
  connect(&job_, &QFutureWatcher<Status>::finished, this, [this] {
    const Status s = job_.result();
    if (!s.ok()) return Q_EMIT failed(QString::fromStdString(s.error().message));
    savedRevision_ = jobRevision_;
    Q_EMIT saved(QString::fromStdString(manifest_.string()));
  });
  connect(&document_, &ProjectDocument::changed, this, &Autosaver::documentChanged);
  timer_.start();
}

Autosaver::~Autosaver() {
  job_.waitForFinished();
  // Closed normally: the autosave is not needed, whatever the document's state (a close with
  // changes has been asked about).
  clear();
  lock_.reset();
  std::error_code ec;
  fs::remove_all(folder_, ec);
}

void Autosaver::adopt(OrphanedAutosave recovered) {
  adopted_ = std::move(recovered);
}

void Autosaver::documentChanged(const ChangeEvent& event) {
  if (event.kind != ChangeEvent::Kind::Saved || document_.isModified()) return;
  // Saved: what the autosave held is in the project now.
  job_.waitForFinished();
  clear();
  savedRevision_ = document_.editRevision();
  if (adopted_) {
    discardAutosave(adopted_->autosave);
    adopted_.reset();
  }
}

void Autosaver::clear() {
  std::error_code ec;
  fs::remove(folder_ / kNoteFile, ec);
  fs::remove(manifest_, ec);
  lastSaved_ = QDateTime();
}

std::string Autosaver::note(const QDateTime& when) const {
  nlohmann::json note;
  note["original"] =
      document_.path().empty() ? std::string() : fs::absolute(document_.path()).string();
  note["saved_at"] = when.toString(Qt::ISODateWithMs).toStdString();
  return note.dump(2) + "\n";
}

void Autosaver::tick() {
  if (job_.isRunning() || !document_.isModified() || document_.editRevision() == savedRevision_)
    return;
  std::error_code ec;
  fs::create_directories(folder_, ec);
  if (!lock_) {
    auto lock = project::ProjectLock::acquire(manifest_, project::ProjectLock::Mode::Exclusive,
                                              std::chrono::milliseconds(0), "aspect-editor");
    if (!lock) return Q_EMIT failed(QString::fromStdString(lock.error().message));
    lock_ = std::move(*lock);
  }
  // A copy, saved off the UI thread: the artist goes on editing meanwhile.
  auto copy = std::make_shared<project::Project>(document_.project());
  jobRevision_ = document_.editRevision();
  const QDateTime now = QDateTime::currentDateTime();
  lastSaved_ = now;
  const fs::path manifest = manifest_, notePath = folder_ / kNoteFile;
  job_.setFuture(QtConcurrent::run([copy, manifest, notePath, text = note(now)]() -> Status {
    if (Status s = copy->save(manifest); !s.ok()) return s;
    return writeFileAtomically(notePath, text);
  }));
}

Status Autosaver::saveNow() {
  job_.waitForFinished();
  if (!document_.isModified() || document_.editRevision() == savedRevision_) return {};
  std::error_code ec;
  fs::create_directories(folder_, ec);
  if (!lock_) {
    auto lock = project::ProjectLock::acquire(manifest_, project::ProjectLock::Mode::Exclusive,
                                              std::chrono::milliseconds(0), "aspect-editor");
    if (!lock) return lock.error();
    lock_ = std::move(*lock);
  }
  project::Project copy = document_.project();
  const QDateTime now = QDateTime::currentDateTime();
  if (Status s = copy.save(manifest_); !s.ok()) return s;
  if (Status s = writeFileAtomically(folder_ / kNoteFile, note(now)); !s.ok()) return s;
  savedRevision_ = document_.editRevision();
  lastSaved_ = now;
  return {};
}

}  // namespace aspect::editor
