// The Robotiq 2F-85 Modbus RTU driver against a fake gripper on the other end of a pty pair.
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <mutex>
#include <thread>
#include <vector>

#include "tactile/core/error.hpp"
#include "tactile/services/robotiq.hpp"

using namespace tactile;
using namespace tactile::services;

namespace {

/// A fake 2F-85 slave: the register map of the manual, fingers moving 20 counts per status read, an object
/// that blocks the fingers at count 150.
class FakeGripper {
 public:
  enum class Mode { Normal, Silent, BadCrc, Exception, NeverActivates };
  explicit FakeGripper(Mode mode = Mode::Normal) : mode_(mode) {
    termios t{};
    cfmakeraw(&t);
    if (openpty(&master_, &slave_, name_, &t, nullptr) != 0) throw std::runtime_error("openpty failed");
    thread_ = std::thread([this] { run(); });
  }
  ~FakeGripper() {
    stop_ = true;
    thread_.join();
    ::close(master_);
    ::close(slave_);
  }
  std::string path() const { return name_; }
  std::vector<std::vector<uint8_t>> writes() {
    std::lock_guard<std::mutex> l(m_);
    return writes_;
  }
  int object_at = 150;

 private:
  bool read_n(uint8_t* b, size_t n) {
    size_t got = 0;
    while (got < n && !stop_) {
      pollfd p{master_, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      const ssize_t k = ::read(master_, b + got, n - got);
      if (k > 0) got += static_cast<size_t>(k);
    }
    return got == n;
  }
  void reply(std::vector<uint8_t> r) {
    uint16_t crc = modbus_crc(r.data(), r.size());
    if (mode_ == Mode::BadCrc) crc ^= 0x1234;
    r.push_back(crc & 0xFF);
    r.push_back(crc >> 8);
    if (::write(master_, r.data(), r.size()) < 0) return;
  }
  void run() {
    uint8_t h[2];
    while (!stop_) {
      if (!read_n(h, 2)) return;
      std::vector<uint8_t> f(h, h + 2);
      const size_t rest = h[1] == 0x10 ? 13 : 6;  // FC16: addr(2) n(2) bytes(1) data(6) crc(2); FC4: addr n crc
      std::vector<uint8_t> b(rest);
      if (!read_n(b.data(), rest)) return;
      f.insert(f.end(), b.begin(), b.end());
      const uint16_t crc = static_cast<uint16_t>(f[f.size() - 2] | (f[f.size() - 1] << 8));
      if (modbus_crc(f.data(), f.size() - 2) != crc) continue;  // a real slave ignores a bad frame
      if (mode_ == Mode::Silent) continue;
      if (mode_ == Mode::Exception) {
        reply({f[0], static_cast<uint8_t>(f[1] | 0x80), 0x02});
        continue;
      }
      if (f[1] == 0x10) {
        {
          std::lock_guard<std::mutex> l(m_);
          writes_.push_back(f);
        }
        const uint8_t action = f[7];
        if (!(action & 1)) sta_ = 0, reads_since_act_ = 0;
        act_ = action & 1;
        gto_ = (action >> 3) & 1;
        req_ = f[10];
        force_ = f[12];
        reply({f[0], 0x10, 0x03, 0xE8, 0x00, 0x03});
      } else if (f[1] == 0x04) {
        if (act_ && mode_ != Mode::NeverActivates && ++reads_since_act_ >= 2) sta_ = 3;
        int obj = 0;
        if (gto_) {
          const int limit = req_ > pos_ ? std::min<int>(req_, object_at) : req_;
          pos_ = pos_ < limit ? std::min(limit, pos_ + 20) : std::max(limit, pos_ - 20);
          if (pos_ == req_) obj = 3;
          else if (pos_ == object_at && req_ > object_at) obj = 2;
        }
        const uint8_t status = static_cast<uint8_t>(act_ | (gto_ << 3) | (sta_ << 4) | (obj << 6));
        const uint8_t current = obj == 2 ? static_cast<uint8_t>(force_ / 4 + 10) : 0;
        reply({f[0], 0x04, 0x06, status, 0x00, 0x00, static_cast<uint8_t>(req_), static_cast<uint8_t>(pos_), current});
      }
    }
  }
  Mode mode_;
  int master_ = -1, slave_ = -1;
  char name_[128] = {};
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::mutex m_;
  std::vector<std::vector<uint8_t>> writes_;
  int act_ = 0, gto_ = 0, sta_ = 0, reads_since_act_ = 0, req_ = 0, pos_ = 0, force_ = 0;
};

RobotiqOptions opts(const std::string& port) {
  RobotiqOptions o;
  o.port = port;
  o.timeout_ms = 200;
  o.activation_timeout_s = 1.0;
  return o;
}

}  // namespace

TEST(ModbusCrc, KnownFrame) {
  // The 2F-85 manual's "read status" request: 09 04 07 D0 00 03 -> CRC bytes B1 CE.
  const uint8_t req[] = {0x09, 0x04, 0x07, 0xD0, 0x00, 0x03};
  const uint16_t crc = modbus_crc(req, sizeof req);
  EXPECT_EQ(crc & 0xFF, 0xB1);
  EXPECT_EQ(crc >> 8, 0xCE);
}

TEST(RobotiqDriver, ActivatesCommandsAndReads) {
  FakeGripper fake;
  RobotiqModbusDriver d(opts(fake.path()));
  auto w = fake.writes();
  ASSERT_GE(w.size(), 2u);
  EXPECT_EQ(w[0][7], 0x00);  // rACT = 0 (reset) first
  EXPECT_EQ(w[1][7], 0x01);  // then rACT = 1
  EXPECT_EQ(w[1][2], 0x03);
  EXPECT_EQ(w[1][3], 0xE8);  // register 0x03E8
  EXPECT_NEAR(d.read().opening_mm, 85.0, 1e-9);
  EXPECT_TRUE(std::isnan(d.read().object_lift_mm));

  grasp::GripperCommand c;
  c.opening_mm = 40.0;
  c.speed_mmps = 150.0;
  c.force_n = 235.0;
  d.command(c);
  w = fake.writes();
  const auto& last = w.back();
  EXPECT_EQ(last[7], 0x09);  // rACT | rGTO
  EXPECT_EQ(last[10], d.position_count(40.0));
  EXPECT_EQ(last[11], 255);
  EXPECT_EQ(last[12], 255);
  EXPECT_EQ(d.position_count(85.0), 0);
  EXPECT_EQ(d.speed_count(20.0), 0);
  for (int i = 0; i < 10; ++i) d.update(0.01);
  EXPECT_EQ(d.read().status, grasp::GripperStatus::AtTarget);
  EXPECT_NEAR(d.read().opening_mm, d.opening_from_count(d.position_count(40.0)), 1e-9);

  c.opening_mm = 0.0;  // closes onto the object at count 150
  c.force_n = 100.0;
  d.command(c);
  for (int i = 0; i < 10; ++i) d.update(0.01);
  EXPECT_EQ(d.read().status, grasp::GripperStatus::StoppedOnContact);
  EXPECT_NEAR(d.read().opening_mm, d.opening_from_count(150), 1e-9);
  EXPECT_GT(d.read().force_n, 0.0);
}

TEST(RobotiqDriver, SilentGripperIsAnIoError) {
  FakeGripper fake(FakeGripper::Mode::Silent);
  try {
    RobotiqModbusDriver d(opts(fake.path()));
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("no answer"), std::string::npos) << e.what();
  }
}

TEST(RobotiqDriver, BadCrcAndExceptionsAreReported) {
  {
    FakeGripper fake(FakeGripper::Mode::BadCrc);
    EXPECT_THROW(RobotiqModbusDriver d(opts(fake.path())), IoError);
  }
  {
    FakeGripper fake(FakeGripper::Mode::Exception);
    try {
      RobotiqModbusDriver d(opts(fake.path()));
      FAIL();
    } catch (const IoError&) {
      FAIL() << "an exception answer is not an I/O error";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("Modbus exception 2"), std::string::npos) << e.what();
    }
  }
  {
    FakeGripper fake(FakeGripper::Mode::NeverActivates);
    EXPECT_THROW(RobotiqModbusDriver d(opts(fake.path())), IoError);
  }
}

TEST(RobotiqDriver, BadOptionsAndPorts) {
  auto o = opts("/nonexistent/tty");
  EXPECT_THROW(RobotiqModbusDriver{o}, IoError);
  o.slave_id = 0;
  EXPECT_THROW(RobotiqModbusDriver{o}, InvalidInput);
  o = opts("/dev/null");
  o.baud = 1234;
  EXPECT_THROW(RobotiqModbusDriver{o}, InvalidInput);
}
