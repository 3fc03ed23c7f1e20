# The perception of one real FingerVision: the camera (a V4L2 device by default, or a video file), marker
# tracking into displacement fields, the LSTM contact-event classifier and PixelMotionNet with its forecasts.
# Run the gripper and the orchestrator beside it (on this machine or another one on the same domain), or
# record the session:
#   tactile launch deploy/launch/fingervision.yaml --set source=v4l2:/dev/video0
#   tactile launch deploy/launch/fingervision.yaml --set source=video:session.mp4,loop=1 --set sensor=right
#   tactile record -o session.mcap      # in another terminal
# The tracker takes its reference over the first frames: start it with nothing touching the gel (or send
# `tactile pub command tactile_msgs/msg/Command '{target: displacement, verb: rereference}' --once`).
name: fingervision
args:
  sensor: left
  source: "v4l2:/dev/video0,width=640,height=480,fps=30"
  models: models
  # The markers of this sensor: a profile written by `tactile calibrate` (path or name), or auto (measured
  # on the first frames).
  profile: auto
processes:
  - name: camera
    command: tactile-camera
    args: [--sensor, "${sensor}=${source}"]
  - name: displacement
    command: tactile-displacement
    args: [--sensor, "${sensor}", --sensor-profile, "${profile}"]
  - name: classifier
    command: tactile-classifier
    args: [--sensor, "${sensor}", --model, "${models}/lstm.tnn"]
  - name: predictor
    command: tactile-predictor
    args: [--sensor, "${sensor}", --model, "${models}/pixelmotionnet.tnn", --classifier, "${models}/lstm.tnn"]
