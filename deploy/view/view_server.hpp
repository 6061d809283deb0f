#pragma once
/// The live view: a small HTTP server (loopback by default) that serves a web page drawing
/// a run in the browser, fed from its recording as the file grows (a running mission) or
/// whole (a replay). The page gets the frames over server-sent events; a kill button goes
/// through a handler the owner gives (the launcher's failure path).
#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "idl/proto/recording.hpp"

namespace httplib {
class Server;
}

namespace swarm {

struct ViewOptions {
  /// Address to listen on; loopback unless the user asks otherwise.
  std::string host = "127.0.0.1";
  /// TCP port; 0: any free one (see ViewServer::port()).
  int port = 0;
  /// The recording to show; it may not exist yet (a run about to start).
  std::string recording_path;
  /// A finished recording (play / pause / seek), not a running mission.
  bool replay = false;
  /// Kills robot `id`'s agent; returns what happened, for the page. None: no kill button.
  std::function<std::string(int id)> kill;
};

/// A file for the recording a live view reads when no --record is given: in a fresh
/// folder only this user can enter (mkdtemp), both removed at destruction.
class TemporaryRecording {
 public:
  /// @throws std::runtime_error if the folder cannot be made.
  explicit TemporaryRecording(const std::string& prefix);
  ~TemporaryRecording();
  TemporaryRecording(const TemporaryRecording&) = delete;
  TemporaryRecording& operator=(const TemporaryRecording&) = delete;
  const std::string& path() const { return path_; }
  /// The fresh folder itself (other temporary files of a run may go there too).
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  std::string path_;
};

/// JSON of a recording's header and of one step, as the page reads them.
std::string header_json(const RecordingHeader& h);
std::string step_json(const RecordedStep& s);

class ViewServer {
 public:
  /// Binds the port and starts serving and reading the recording, in threads of its own.
  /// @throws std::runtime_error if the port cannot be bound.
  explicit ViewServer(ViewOptions options);
  /// Stops serving.
  ~ViewServer();
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  int port() const { return port_; }
  /// http://HOST:PORT/
  std::string url() const;
  /// Steps read from the recording so far.
  std::size_t steps_read() const;

 private:
  void tail_loop();
  void install_routes();

  ViewOptions options_;
  std::unique_ptr<httplib::Server> server_;
  int port_ = 0;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::string header_;
  std::vector<std::string> steps_;
  std::string summary_;
  std::string warning_;
  std::atomic<bool> stopping_{false};
  std::thread tail_thread_;
  std::thread http_thread_;
};

}  // namespace swarm
