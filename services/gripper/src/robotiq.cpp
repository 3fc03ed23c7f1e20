#include "tactile/services/robotiq.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>

#include "tactile/core/error.hpp"

namespace tactile::services {
namespace {

speed_t baud_constant(int baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
  }
  throw InvalidInput("serial port: baud rate " + std::to_string(baud) + " is not 9600..230400");
}

std::string hex(const std::vector<uint8_t>& b) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (uint8_t x : b) {
    s += d[x >> 4];
    s += d[x & 15];
    s += ' ';
  }
  return s;
}

uint8_t clamp_byte(double v) { return static_cast<uint8_t>(std::clamp(std::lround(v), 0L, 255L)); }

}  // namespace

uint16_t modbus_crc(const uint8_t* data, size_t n) {
  uint16_t crc = 0xFFFF;
  for (size_t i = 0; i < n; ++i) {
    crc ^= data[i];
    for (int b = 0; b < 8; ++b) crc = (crc & 1) ? static_cast<uint16_t>((crc >> 1) ^ 0xA001) : static_cast<uint16_t>(crc >> 1);
  }
  return crc;
}

SerialPort::SerialPort(const std::string& path, int baud) : path_(path) {
  const speed_t speed = baud_constant(baud);
  fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (fd_ < 0) throw IoError("serial port '" + path + "': cannot open: " + std::strerror(errno));
  termios t{};
  if (tcgetattr(fd_, &t) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    throw IoError("serial port '" + path + "': not a terminal: " + why);
  }
  cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS);
  cfsetispeed(&t, speed);
  cfsetospeed(&t, speed);
  if (tcsetattr(fd_, TCSANOW, &t) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    throw IoError("serial port '" + path + "': cannot configure: " + why);
  }
}

SerialPort::~SerialPort() {
  if (fd_ >= 0) ::close(fd_);
}

void SerialPort::write_all(const std::vector<uint8_t>& bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
      pollfd p{fd_, POLLOUT, 0};
      ::poll(&p, 1, 100);
      continue;
    }
    if (n < 0) throw IoError("serial port '" + path_ + "': write failed: " + std::strerror(errno));
    done += static_cast<size_t>(n);
  }
}

std::vector<uint8_t> SerialPort::read_exact(size_t n, int timeout_ms) {
  std::vector<uint8_t> out;
  out.reserve(n);
  uint8_t buf[256];
  while (out.size() < n) {
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, timeout_ms);
    if (r < 0 && errno == EINTR) continue;
    if (r == 0) {
      throw IoError("serial port '" + path_ + "': no answer within " + std::to_string(timeout_ms) + " ms (got " +
                    std::to_string(out.size()) + " of " + std::to_string(n) + " bytes)");
    }
    if (r < 0 || (p.revents & (POLLERR | POLLNVAL))) throw IoError("serial port '" + path_ + "': read failed");
    const ssize_t k = ::read(fd_, buf, std::min(sizeof buf, n - out.size()));
    if (k < 0 && (errno == EAGAIN || errno == EINTR)) continue;
    if (k <= 0) throw IoError("serial port '" + path_ + "': closed by the other side");
    out.insert(out.end(), buf, buf + k);
  }
  return out;
}

void SerialPort::flush_input() { tcflush(fd_, TCIFLUSH); }

void RobotiqOptions::validate() const {
  auto bad = [](const std::string& w) { throw InvalidInput("robotiq driver: " + w); };
  if (port.empty()) bad("no serial port");
  if (slave_id == 0 || slave_id > 247) bad("slave id " + std::to_string(slave_id) + " is not 1..247");
  if (timeout_ms < 1 || timeout_ms > 10000) bad("timeout_ms = " + std::to_string(timeout_ms) + " is not 1..10000");
  if (!(std::isfinite(open_mm) && open_mm > 0)) bad("open_mm must be > 0");
  if (!(std::isfinite(closed_count) && closed_count > 0 && closed_count <= 255)) bad("closed_count must be in (0, 255]");
  if (!(std::isfinite(newton_per_ma) && newton_per_ma >= 0)) bad("newton_per_ma must be >= 0");
  if (!(std::isfinite(activation_timeout_s) && activation_timeout_s > 0)) bad("activation_timeout_s must be > 0");
  limits.validate();
}

RobotiqModbusDriver::RobotiqModbusDriver(RobotiqOptions options)
    : options_((options.validate(), std::move(options))), port_(options_.port, options_.baud) {
  write_outputs(0x00, 0, 0, 0);  // reset (rACT = 0)
  write_outputs(0x01, 0, 0, 0);  // activate
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(options_.activation_timeout_s);
  for (;;) {
    const auto in = read_inputs();
    if (((in[0] >> 4) & 3) == 3) break;
    if (in[2] != 0 && in[2] != 0x05 && in[2] != 0x07) {  // 0x05/0x07: activation/reset in progress
      throw Error("robotiq on '" + options_.port + "': fault 0x" + hex({in[2]}) + "during activation");
    }
    if (std::chrono::steady_clock::now() > end) {
      throw IoError("robotiq on '" + options_.port + "': activation did not complete within " +
                    std::to_string(options_.activation_timeout_s) + " s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  update(0.0);
}

uint8_t RobotiqModbusDriver::position_count(double opening_mm) const {
  return clamp_byte((options_.open_mm - opening_mm) / options_.open_mm * options_.closed_count);
}
double RobotiqModbusDriver::opening_from_count(uint8_t count) const {
  return std::max(0.0, options_.open_mm * (1.0 - count / options_.closed_count));
}
uint8_t RobotiqModbusDriver::speed_count(double mmps) const {
  const auto& l = options_.limits;
  return clamp_byte((mmps - l.min_speed_mmps) / (l.max_speed_mmps - l.min_speed_mmps) * 255.0);
}
uint8_t RobotiqModbusDriver::force_count(double n) const {
  const auto& l = options_.limits;
  return clamp_byte((n - l.min_force_n) / (l.max_force_n - l.min_force_n) * 255.0);
}

std::vector<uint8_t> RobotiqModbusDriver::transact(std::vector<uint8_t> request, size_t response_size) {
  const uint16_t crc = modbus_crc(request.data(), request.size());
  request.push_back(static_cast<uint8_t>(crc & 0xFF));
  request.push_back(static_cast<uint8_t>(crc >> 8));
  port_.write_all(request);
  // An exception answer is 5 bytes: read those first, then the rest.
  auto resp = port_.read_exact(std::min<size_t>(5, response_size), options_.timeout_ms);
  const std::string where = "robotiq on '" + options_.port + "'";
  if (resp[0] != options_.slave_id) {
    port_.flush_input();
    throw IoError(where + ": answer from slave " + std::to_string(resp[0]) + ", expected " + std::to_string(options_.slave_id));
  }
  if (resp[1] == (request[1] | 0x80)) {
    if (modbus_crc(resp.data(), 3) != static_cast<uint16_t>(resp[3] | (resp[4] << 8))) {
      throw IoError(where + ": bad CRC in an exception answer: " + hex(resp));
    }
    throw Error(where + ": Modbus exception " + std::to_string(resp[2]) + " for function " + std::to_string(request[1]));
  }
  if (response_size > resp.size()) {
    auto rest = port_.read_exact(response_size - resp.size(), options_.timeout_ms);
    resp.insert(resp.end(), rest.begin(), rest.end());
  }
  const uint16_t got = static_cast<uint16_t>(resp[response_size - 2] | (resp[response_size - 1] << 8));
  if (modbus_crc(resp.data(), response_size - 2) != got) {
    port_.flush_input();
    throw IoError(where + ": bad CRC in the answer " + hex(resp));
  }
  if (resp[1] != request[1]) throw IoError(where + ": answer to function " + std::to_string(resp[1]) + ", expected " + std::to_string(request[1]));
  return resp;
}

void RobotiqModbusDriver::write_outputs(uint8_t action, uint8_t position, uint8_t speed, uint8_t force) {
  transact({options_.slave_id, 0x10, 0x03, 0xE8, 0x00, 0x03, 0x06, action, 0x00, 0x00, position, speed, force}, 8);
}

std::vector<uint8_t> RobotiqModbusDriver::read_inputs() {
  auto r = transact({options_.slave_id, 0x04, 0x07, 0xD0, 0x00, 0x03}, 11);
  if (r[2] != 6) throw IoError("robotiq on '" + options_.port + "': read answer has " + std::to_string(r[2]) + " bytes, expected 6");
  return {r.begin() + 3, r.begin() + 9};
}

void RobotiqModbusDriver::command(const grasp::GripperCommand& c) {
  c.validate();
  uint8_t pos = 0;
  switch (c.mode) {
    case grasp::GripperMode::Position: pos = position_count(c.opening_mm); break;
    case grasp::GripperMode::Stop: pos = position_count(reading_.opening_mm); break;
    case grasp::GripperMode::Open: pos = 0; break;
  }
  last_position_ = pos;
  last_speed_ = speed_count(c.speed_mmps);
  last_force_ = force_count(c.force_n);
  write_outputs(0x09, last_position_, last_speed_, last_force_);  // rACT | rGTO
  reading_.target_opening_mm = opening_from_count(pos);
}

void RobotiqModbusDriver::update(double dt) {
  const auto in = read_inputs();
  const double prev = reading_.opening_mm;
  t_ += dt;
  reading_.time_s = t_;
  reading_.opening_mm = opening_from_count(in[4]);
  reading_.velocity_mmps = dt > 0 ? (reading_.opening_mm - prev) / dt : 0.0;
  reading_.force_n = in[5] * 10.0 * options_.newton_per_ma;
  reading_.target_opening_mm = opening_from_count(in[3]);
  reading_.object_lift_mm = std::nan("");
  const int obj = in[0] >> 6;
  const bool go = (in[0] >> 3) & 1;
  if (in[2] != 0) {
    reading_.status = grasp::GripperStatus::Fault;
    reading_.message = "fault 0x" + hex({in[2]});
  } else if (!go) {
    reading_.status = grasp::GripperStatus::Idle;
    reading_.message.clear();
  } else {
    reading_.status = obj == 0   ? grasp::GripperStatus::Moving
                      : obj == 3 ? grasp::GripperStatus::AtTarget
                                 : grasp::GripperStatus::StoppedOnContact;
    reading_.message = obj == 1 || obj == 2 ? "object detected" : "";
  }
}

}  // namespace tactile::services
