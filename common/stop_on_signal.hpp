#pragma once
/// Calls node.stop() on SIGINT and SIGTERM for the lifetime of this object (one per
/// process). stop() must be async-signal-safe (an atomic store).
#include <atomic>
#include <csignal>

namespace swarm {

/// What a loop without a node of its own stops by: set by stop(), read by the loop.
struct StopFlag {
  std::atomic<bool> requested{false};
  void stop() { requested = true; }
};

template <class Node>
class StopOnSignal {
 public:
  explicit StopOnSignal(Node& node) {
    target() = &node;
    std::signal(SIGINT, &handle);
    std::signal(SIGTERM, &handle);
  }
  ~StopOnSignal() { target() = nullptr; }
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;

 private:
  static std::atomic<Node*>& target() {
    static std::atomic<Node*> node{nullptr};  // initialised by the constructor, before any signal
    return node;
  }
  static void handle(int) {
    if (Node* node = target().load()) node->stop();
  }
};

}  // namespace swarm
