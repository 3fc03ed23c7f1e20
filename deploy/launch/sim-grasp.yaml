# The whole system on the simulated FingerVision and gripper: two fingers (sensors left and right), each a
# FingerVision rendered live from the gripper simulation's contact state, tracked into displacement fields,
# classified (LSTM) and predicted (PixelMotionNet); the orchestrator closes until making_contact, lifts, and
# tightens on detected or predicted slip while weights are added to the object.
#   tactile launch deploy/launch/sim-grasp.yaml --set object=cup
# Real hardware: replace sim-live by v4l2:/dev/videoN in the camera's --sensor and the gripper's --driver.
name: sim-grasp
args:
  object: bottle
  models: models
  size: 640x480
processes:
  - name: gripper
    command: tactile-gripper
    args: [--object, "${object}", --left-sensor, left, --right-sensor, right,
           --weights-at, "9", "11", "13", "15"]
  - name: camera
    command: tactile-camera
    args: [--sensor, "left=sim-live", --sensor, "right=sim-live", --size, "${size}"]
  - name: displacement
    command: tactile-displacement
    args: [--sensor, "left,right", --sensor-profile, fingervision-sim-640]
  - name: classifier
    command: tactile-classifier
    args: [--sensor, "left,right", --model, "${models}/lstm.tnn"]
  - name: predictor
    command: tactile-predictor
    args: [--sensor, "left,right", --model, "${models}/pixelmotionnet.tnn", --classifier, "${models}/lstm.tnn"]
  - name: orchestrator
    command: tactile-orchestrator
    # --auto-start waits until both classifiers report noncontact (the displacement service has taken its
    # reference on the untouched gel and the LSTM runs), then grasps.
    args: [--sensors, "left,right", --auto-start]
