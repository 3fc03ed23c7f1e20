#pragma once
// A real gripper driver: Robotiq 2F-85 over Modbus RTU on a serial port (RS-485 adapter; what the paper used).
// Register map (Robotiq 2F-85 instruction manual, Modbus RTU):
//   output (robot -> gripper), 3 registers at 0x03E8, written with function 16:
//     byte 0 ACTION_REQUEST: rACT bit 0 (activate), rGTO bit 3 (go to the requested position), rATR bit 4
//     byte 1, 2 reserved; byte 3 POSITION_REQUEST 0 (open) .. 255 (closed); byte 4 SPEED; byte 5 FORCE
//   input (gripper -> robot), 3 registers at 0x07D0, read with function 4:
//     byte 0 GRIPPER_STATUS: gACT bit 0, gGTO bit 3, gSTA bits 4-5 (3: activation complete), gOBJ bits 6-7
//            (0 moving, 1 stopped on an object while opening, 2 ... while closing, 3 at the requested position)
//     byte 1 reserved; byte 2 FAULT; byte 3 POSITION_REQUEST echo; byte 4 POSITION; byte 5 CURRENT (x 10 mA)
//   frames: slave id (9), function, data, CRC-16/MODBUS (poly 0xA001, init 0xFFFF, low byte first).
#include <cstdint>
#include <string>
#include <vector>

#include "tactile/services/gripper_driver.hpp"

namespace tactile::services {

/// CRC-16/MODBUS of a frame body.
uint16_t modbus_crc(const uint8_t* data, size_t n);

/// A raw 8N1 serial port (termios), with read timeouts. Throws IoError naming the port.
class SerialPort {
 public:
  SerialPort(const std::string& path, int baud);
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;
  void write_all(const std::vector<uint8_t>& bytes);
  /// Reads exactly n bytes or throws IoError after timeout_ms without progress.
  std::vector<uint8_t> read_exact(size_t n, int timeout_ms);
  /// Drops unread input (after an error, to resynchronise).
  void flush_input();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

struct RobotiqOptions {
  std::string port = "/dev/ttyUSB0";
  int baud = 115200;
  uint8_t slave_id = 9;
  int timeout_ms = 100;
  /// Calibration: opening at POSITION 0 and the POSITION count of fully closed fingers.
  double open_mm = 85.0;
  double closed_count = 230.0;
  /// Grip force estimated from the motor current (the 2F-85 does not measure force), N per mA.
  double newton_per_ma = 0.1;
  /// Activation must complete within this time, s.
  double activation_timeout_s = 10.0;
  grasp::GripperParams limits;
  void validate() const;
};

class RobotiqModbusDriver : public GripperDriver {
 public:
  /// Opens the port and activates the gripper (rACT 0 -> 1, waits for gSTA = 3).
  /// Throws IoError when the port or the gripper does not answer, Error on a Modbus exception or fault.
  explicit RobotiqModbusDriver(RobotiqOptions options);
  std::string name() const override { return "robotiq_2f85@" + options_.port; }
  void command(const grasp::GripperCommand& c) override;
  void update(double dt) override;
  grasp::GripperReading read() const override { return reading_; }

  /// Register byte conversions (public for tests).
  uint8_t position_count(double opening_mm) const;
  double opening_from_count(uint8_t count) const;
  uint8_t speed_count(double mmps) const;
  uint8_t force_count(double n) const;

 private:
  std::vector<uint8_t> transact(std::vector<uint8_t> request, size_t response_size);
  void write_outputs(uint8_t action, uint8_t position, uint8_t speed, uint8_t force);
  std::vector<uint8_t> read_inputs();

  RobotiqOptions options_;
  SerialPort port_;
  grasp::GripperReading reading_;
  double t_ = 0.0;
  uint8_t last_position_ = 0, last_speed_ = 0, last_force_ = 0;
};

}  // namespace tactile::services
