// Momenta — SocketCAN CanPort (see socketcan_port.h for the contract and its limits).
#include "momenta/drivers/socketcan_port.h"

#include "momenta/drivers/socketcan_frames.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/netlink.h>
#include <linux/can/raw.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>

namespace momenta {
namespace drivers {
namespace {

// The HAL error layout IS the kernel's: these must agree (can_error.h).
static_assert(platform::kErrorClassBusOff == CAN_ERR_BUSOFF, "error layout");
static_assert(platform::kErrorClassRestarted == CAN_ERR_RESTARTED, "error layout");
static_assert(platform::kErrorClassController == CAN_ERR_CRTL, "error layout");
static_assert(platform::kErrorClassCounters == CAN_ERR_CNT, "error layout");
static_assert(platform::kControllerRxPassive == CAN_ERR_CRTL_RX_PASSIVE, "error layout");
static_assert(platform::kControllerTxPassive == CAN_ERR_CRTL_TX_PASSIVE, "error layout");
static_assert(platform::kControllerActive == CAN_ERR_CRTL_ACTIVE, "error layout");
static_assert(sizeof(platform::CanFrame::data) == CANFD_MAX_DLEN, "FD payload size");

void copy_name(char* out, std::size_t out_size, const char* in) {
  std::size_t i = 0;
  for (; in != nullptr && i + 1 < out_size && in[i] != '\0'; ++i) out[i] = in[i];
  out[i] = '\0';
}

}  // namespace

namespace socketcan {

KernelFrameKind from_kernel(const struct canfd_frame& in, std::size_t bytes,
                            platform::CanFrame& out) {
  const bool fd = bytes == CANFD_MTU;
  if (!fd && bytes != CAN_MTU) return KernelFrameKind::kMalformed;
  if ((in.can_id & CAN_RTR_FLAG) != 0u && (in.can_id & CAN_ERR_FLAG) == 0u) {
    return KernelFrameKind::kUnsupported;
  }
  platform::CanFrame f;
  f.length = in.len;
  if ((in.can_id & CAN_ERR_FLAG) != 0u) {
    // Error frames are classic-sized; the class bits move to id (can_error.h).
    if (fd || in.len > CAN_MAX_DLEN) return KernelFrameKind::kMalformed;
    f.error = true;
    f.id = in.can_id & CAN_ERR_MASK;
    std::memcpy(f.data, in.data, CAN_MAX_DLEN);
    f.length = CAN_MAX_DLEN;
    out = f;
    return KernelFrameKind::kError;
  }
  f.fd = fd;
  f.bit_rate_switch = fd && (in.flags & CANFD_BRS) != 0;
  f.extended = (in.can_id & CAN_EFF_FLAG) != 0u;
  f.id = in.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  if (!platform::valid_length(f)) return KernelFrameKind::kMalformed;
  std::memcpy(f.data, in.data, f.length);
  out = f;
  return KernelFrameKind::kData;
}

std::size_t to_kernel(const platform::CanFrame& in, struct canfd_frame& out) {
  std::memset(&out, 0, sizeof out);
  out.can_id = in.id | (in.extended ? CAN_EFF_FLAG : 0u);
  out.len = in.length;
  if (in.fd && in.bit_rate_switch) out.flags = CANFD_BRS;
  std::memcpy(out.data, in.data, in.length <= CANFD_MAX_DLEN ? in.length : CANFD_MAX_DLEN);
  return in.fd ? CANFD_MTU : CAN_MTU;  // a classic frame is written as a struct can_frame
}

}  // namespace socketcan

void SocketCanPort::set_error(const char* what, int errno_value) {
  if (errno_value != 0) {
    std::snprintf(error_, sizeof error_, "%s: %s (errno %d)", what, std::strerror(errno_value),
                  errno_value);
  } else {
    std::snprintf(error_, sizeof error_, "%s", what);
  }
}

bool SocketCanPort::kernel_has_can(char* reason, std::size_t reason_size) {
  const int s = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (s < 0) {
    const int e = errno;
    if (reason != nullptr && reason_size > 0) {
      std::snprintf(reason, reason_size, "socket(AF_CAN, SOCK_RAW, CAN_RAW): %s (errno %d)",
                    std::strerror(e), e);
    }
    return false;
  }
  ::close(s);
  return true;
}

bool SocketCanPort::open(const char* interface_name, const SocketCanOptions& options) {
  close();
  error_[0] = '\0';
  counters_ = platform::CanPortCounters{};
  state_ = platform::BusState::kActive;
  unsupported_frames_ = 0;
  malformed_frames_ = 0;
  if (interface_name == nullptr || interface_name[0] == '\0' ||
      std::strlen(interface_name) >= IFNAMSIZ) {
    set_error("SocketCanPort::open: interface name empty or longer than IFNAMSIZ-1", 0);
    return false;
  }
  copy_name(interface_name_, sizeof interface_name_, interface_name);

  const int s = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (s < 0) {
    set_error("socket(AF_CAN, SOCK_RAW, CAN_RAW)", errno);
    return false;
  }
  auto fail = [&](const char* what) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s on '%s'", what, interface_name_);
    set_error(buf, errno);
    ::close(s);
    return false;
  };

  struct ifreq ifr;
  std::memset(&ifr, 0, sizeof ifr);
  copy_name(ifr.ifr_name, sizeof ifr.ifr_name, interface_name_);
  if (::ioctl(s, SIOCGIFINDEX, &ifr) < 0) return fail("ioctl(SIOCGIFINDEX) (no such interface?)");
  interface_index_ = ifr.ifr_ifindex;
  if (::ioctl(s, SIOCGIFMTU, &ifr) < 0) return fail("ioctl(SIOCGIFMTU)");
  const bool interface_fd = ifr.ifr_mtu == static_cast<int>(CANFD_MTU);

  fd_enabled_ = false;
  if (options.enable_fd && interface_fd) {
    const int on = 1;
    if (::setsockopt(s, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) < 0) {
      return fail("setsockopt(CAN_RAW_FD_FRAMES)");
    }
    fd_enabled_ = true;
  }
  // Accept every data frame except RTR (CanFrame cannot carry it).
  struct can_filter all;
  all.can_id = 0;
  all.can_mask = CAN_RTR_FLAG;
  if (::setsockopt(s, SOL_CAN_RAW, CAN_RAW_FILTER, &all, sizeof all) < 0) {
    return fail("setsockopt(CAN_RAW_FILTER)");
  }
  const can_err_mask_t err_mask = options.receive_error_frames ? CAN_ERR_MASK : 0u;
  if (::setsockopt(s, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0) {
    return fail("setsockopt(CAN_RAW_ERR_FILTER)");
  }
  const int on = 1;
  if (::setsockopt(s, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) < 0) {
    return fail("setsockopt(SO_RXQ_OVFL)");
  }
  if (options.receive_buffer_bytes > 0 &&
      ::setsockopt(s, SOL_SOCKET, SO_RCVBUF, &options.receive_buffer_bytes,
                   sizeof options.receive_buffer_bytes) < 0) {
    return fail("setsockopt(SO_RCVBUF)");
  }
  struct sockaddr_can addr;
  std::memset(&addr, 0, sizeof addr);
  addr.can_family = AF_CAN;
  addr.can_ifindex = interface_index_;
  if (::bind(s, reinterpret_cast<struct sockaddr*>(&addr), sizeof addr) < 0) {
    return fail("bind(AF_CAN)");
  }
  socket_ = s;
  return true;
}

void SocketCanPort::close() {
  if (socket_ >= 0) ::close(socket_);
  socket_ = -1;
}

platform::TxResult SocketCanPort::send(const platform::CanFrame& frame) {
  platform::TxResult result = platform::check_tx_frame(frame, fd_enabled_);
  if (result == platform::TxResult::kOk && socket_ < 0) result = platform::TxResult::kError;
  if (result == platform::TxResult::kOk && state_ == platform::BusState::kBusOff) {
    result = platform::TxResult::kBusOff;
  }
  if (result != platform::TxResult::kOk) {
    ++counters_.tx_dropped;
    return result;
  }
  struct canfd_frame out;
  const std::size_t size = socketcan::to_kernel(frame, out);
  const ssize_t n = ::write(socket_, &out, size);
  if (n == static_cast<ssize_t>(size)) {
    ++counters_.tx_frames;
    return platform::TxResult::kOk;
  }
  ++counters_.tx_dropped;
  if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) {
    return platform::TxResult::kWouldBlock;
  }
  set_error(n < 0 ? "write(CAN_RAW)" : "write(CAN_RAW): short write", n < 0 ? errno : 0);
  return platform::TxResult::kError;
}

platform::RxResult SocketCanPort::receive(platform::CanFrame& frame) {
  if (socket_ < 0) return platform::RxResult::kError;
  // Bounded: skip at most a few unsupported (RTR) frames per call.
  for (int attempt = 0; attempt < 4; ++attempt) {
    struct canfd_frame in;
    struct iovec iov;
    iov.iov_base = &in;
    iov.iov_len = sizeof in;
    alignas(struct cmsghdr) char control[CMSG_SPACE(sizeof(std::uint32_t))];
    struct msghdr msg;
    std::memset(&msg, 0, sizeof msg);
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(socket_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) return platform::RxResult::kEmpty;
      set_error("recvmsg(CAN_RAW)", errno);
      return platform::RxResult::kError;
    }
    for (struct cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t dropped = 0;
        std::memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
        counters_.rx_overflow = dropped;  // the kernel's cumulative count for this socket
      }
    }
    platform::CanFrame out;
    switch (socketcan::from_kernel(in, static_cast<std::size_t>(n), out)) {
      case socketcan::KernelFrameKind::kUnsupported:
        ++unsupported_frames_;
        continue;
      case socketcan::KernelFrameKind::kMalformed:
        ++malformed_frames_;
        set_error("recvmsg(CAN_RAW): malformed frame (size or length)", 0);
        return platform::RxResult::kError;
      case socketcan::KernelFrameKind::kError: {
        const platform::BusState next = platform::next_bus_state(state_, out);
        if (next == platform::BusState::kBusOff && state_ != platform::BusState::kBusOff) {
          ++counters_.bus_off_events;
        }
        state_ = next;
        ++counters_.error_frames;
        frame = out;
        return platform::RxResult::kErrorFrame;
      }
      case socketcan::KernelFrameKind::kData:
        break;
    }
    ++counters_.rx_frames;
    frame = out;
    return platform::RxResult::kFrame;
  }
  return platform::RxResult::kEmpty;
}

platform::PortStatus SocketCanPort::set_filters(const platform::CanFilter* filters,
                                                std::size_t count) {
  const platform::PortStatus status = platform::check_filters(filters, count);
  if (status != platform::PortStatus::kOk) return status;
  if (socket_ < 0) return platform::PortStatus::kError;
  struct can_filter k[platform::kMaxCanFilters];
  for (std::size_t i = 0; i < count; ++i) {
    const platform::CanFilter& f = filters[i];
    // RTR frames never match (CanFrame cannot carry them); the EFF flag joins the mask
    // when the filter names a format.
    k[i].can_id = f.id | (f.format == platform::IdFormat::kExtended ? CAN_EFF_FLAG : 0u);
    k[i].can_mask = f.mask | CAN_RTR_FLAG |
                    (f.format == platform::IdFormat::kAny ? 0u : CAN_EFF_FLAG);
  }
  if (::setsockopt(socket_, SOL_CAN_RAW, CAN_RAW_FILTER, count > 0 ? k : nullptr,
                   static_cast<socklen_t>(count * sizeof(struct can_filter))) < 0) {
    set_error("setsockopt(CAN_RAW_FILTER)", errno);
    return platform::PortStatus::kError;
  }
  return status;
}

platform::PortStatus SocketCanPort::restart() {
  if (socket_ < 0) {
    set_error("SocketCanPort::restart: port not open", 0);
    return platform::PortStatus::kError;
  }
  // RTM_NEWLINK { ifinfomsg, IFLA_LINKINFO { IFLA_INFO_KIND "can", IFLA_INFO_DATA {
  // IFLA_CAN_RESTART = 1 } } } — what iproute2 sends for `type can restart`.
  struct Request {
    struct nlmsghdr header;
    struct ifinfomsg info;
    char attributes[64];
  } request;
  std::memset(&request, 0, sizeof request);
  request.header.nlmsg_len = NLMSG_LENGTH(sizeof(struct ifinfomsg));
  request.header.nlmsg_type = RTM_NEWLINK;
  request.header.nlmsg_flags = NLM_F_REQUEST | NLM_F_ACK;
  request.header.nlmsg_seq = 1;
  request.info.ifi_family = AF_UNSPEC;
  request.info.ifi_index = interface_index_;
  auto put = [&](unsigned short type, const void* data, std::size_t size) {
    auto* a = reinterpret_cast<struct rtattr*>(reinterpret_cast<char*>(&request) +
                                               NLMSG_ALIGN(request.header.nlmsg_len));
    a->rta_type = type;
    a->rta_len = static_cast<unsigned short>(RTA_LENGTH(size));
    if (size > 0) std::memcpy(RTA_DATA(a), data, size);
    request.header.nlmsg_len = NLMSG_ALIGN(request.header.nlmsg_len) + RTA_ALIGN(a->rta_len);
    return a;
  };
  auto close_nest = [&](struct rtattr* a) {
    a->rta_len = static_cast<unsigned short>(reinterpret_cast<char*>(&request) +
                                             request.header.nlmsg_len -
                                             reinterpret_cast<char*>(a));
  };
  struct rtattr* link_info = put(IFLA_LINKINFO, nullptr, 0);
  put(IFLA_INFO_KIND, "can", 4);
  struct rtattr* info_data = put(IFLA_INFO_DATA, nullptr, 0);
  const std::uint32_t one = 1;
  put(IFLA_CAN_RESTART, &one, sizeof one);
  close_nest(info_data);
  close_nest(link_info);

  const int nl = ::socket(AF_NETLINK, SOCK_RAW | SOCK_CLOEXEC, NETLINK_ROUTE);
  if (nl < 0) {
    set_error("restart: socket(AF_NETLINK)", errno);
    return platform::PortStatus::kError;
  }
  struct sockaddr_nl kernel;
  std::memset(&kernel, 0, sizeof kernel);
  kernel.nl_family = AF_NETLINK;
  if (::sendto(nl, &request, request.header.nlmsg_len, 0,
               reinterpret_cast<struct sockaddr*>(&kernel), sizeof kernel) < 0) {
    set_error("restart: sendto(NETLINK_ROUTE)", errno);
    ::close(nl);
    return platform::PortStatus::kError;
  }
  // rtnetlink handles the request inside sendto(): the acknowledgement is already queued,
  // so a non-blocking read gets it and restart() never waits.
  alignas(struct nlmsghdr) char reply[512];
  const ssize_t n = ::recv(nl, reply, sizeof reply, MSG_DONTWAIT);
  const int recv_errno = errno;
  ::close(nl);
  if (n < static_cast<ssize_t>(NLMSG_LENGTH(sizeof(struct nlmsgerr)))) {
    set_error("restart: no netlink acknowledgement", n < 0 ? recv_errno : 0);
    return platform::PortStatus::kError;
  }
  const auto* header = reinterpret_cast<const struct nlmsghdr*>(reply);
  if (header->nlmsg_type != NLMSG_ERROR) {
    set_error("restart: unexpected netlink reply", 0);
    return platform::PortStatus::kError;
  }
  const auto* ack = reinterpret_cast<const struct nlmsgerr*>(NLMSG_DATA(header));
  const int e = -ack->error;
  if (e == 0) {
    state_ = platform::BusState::kActive;
    return platform::PortStatus::kOk;
  }
  if (e == EBUSY && state_ != platform::BusState::kBusOff) {
    return platform::PortStatus::kOk;  // the kernel refuses to restart a running controller
  }
  set_error("restart: RTM_NEWLINK IFLA_CAN_RESTART", e);
  if (e == EOPNOTSUPP || e == EPERM || e == EACCES) return platform::PortStatus::kNotSupported;
  return platform::PortStatus::kError;
}

}  // namespace drivers
}  // namespace momenta
