// Preloaded into the arm64 agent when it runs under qemu-aarch64 on the test machine
// (tests/process/robot_computer_tests.py), never on a robot. Debian 12's qemu-user (7.2)
// does not translate setsockopt(IP_MULTICAST_IF) and fails it with ENOPROTOOPT; Fast DDS
// 2.9 sets that option on every UDP output socket and drops the socket when it fails, so
// an emulated participant could send nothing. swarm-bc's profiles send no multicast, so
// the option is not needed: its failure is ignored here, every other call is untouched.
#include <dlfcn.h>
#include <netinet/in.h>
#include <sys/socket.h>

extern "C" int setsockopt(int fd, int level, int name, const void* value, socklen_t length) {
  using Setsockopt = int (*)(int, int, int, const void*, socklen_t);
  static const auto real = reinterpret_cast<Setsockopt>(dlsym(RTLD_NEXT, "setsockopt"));
  const int rc = real(fd, level, name, value, length);
  if (rc != 0 && level == IPPROTO_IP && name == IP_MULTICAST_IF) return 0;
  return rc;
}
