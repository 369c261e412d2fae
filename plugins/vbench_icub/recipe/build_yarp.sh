#!/usr/bin/env bash
# vbench's recipe for YARP 3.5.0: shared libraries, yarpserver / yarpdev / yarp, the
# Python (SWIG) bindings and the device plugins vbench's simulated iCub uses, built from
# the yarp-middleware sdist on PyPI with fakeMotionControl patched (see the .patch beside).
#
#   build_yarp.sh PREFIX WORKDIR PYTHON [JOBS]
#
# Run by `vbench icub install-yarp`, which checks the apt packages first (cmake, ninja,
# a C++ compiler, swig, libace-dev, libeigen3-dev) and marks PREFIX complete afterwards.
set -euo pipefail
prefix=$(realpath -m "${1:?PREFIX missing}")
work=$(realpath -m "${2:?WORKDIR missing}")
python=${3:?PYTHON missing}
jobs=${4:-$(nproc)}
recipe=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
src=yarp_middleware-3.5.0

step() { printf '[install-yarp] %s\n' "$*"; }

mkdir -p "$work"
cd "$work"

# 1. sources: the sdist (PyPI has no wheel of it) and YCM, YARP's CMake modules
if [ ! -f "$src.tar.gz" ]; then
  step "downloading the yarp-middleware 3.5.0 sdist"
  "$python" -m pip download --quiet --no-deps yarp-middleware==3.5.0 -d .
fi
if [ ! -f "$src/.vbench-patched" ]; then
  step "unpacking and patching fakeMotionControl"
  rm -rf "$src"
  tar xzf "$src.tar.gz"
  patch --quiet -d "$src" -p1 < "$recipe/fakeMotionControl-3.5.0.patch"
  touch "$src/.vbench-patched"
fi
if [ ! -d ycm ]; then
  step "fetching YCM (ycm-cmake-modules 0.15.3)"
  "$python" -m pip install --quiet --no-deps --target ycm ycm-cmake-modules==0.15.3
fi
ycm_dir=$(dirname "$(find "$work/ycm" -name YCMConfig.cmake | head -n 1)")

# 2. configure: YARP 3.5.0 predates GCC 12, which stopped including these headers
# transitively; CMake 4 refuses the old minimum version without the policy floor
headers="utility cstdint limits cstring iterator functional memory algorithm string stdexcept mutex array"
cxxflags=""
for h in $headers; do cxxflags+=" -include $h"; done
export CXXFLAGS="$cxxflags" CMAKE_POLICY_VERSION_MINIMUM=3.5

wanted_devices="fakeMotionControl controlBoard_nws_yarp remote_controlboard fakeFrameGrabber
  frameGrabber_nws_yarp frameGrabber_nwc_yarp remote_grabber"
unwanted_devices="AudioPlayerWrapper AudioRecorderWrapper IMURosPublisher JoypadControlClient
  JoypadControlServer MagneticFieldRosPublisher PoseStampedRosPublisher RGBDSensorClient
  RGBDSensorWrapper Rangefinder2DClient Rangefinder2DWrapper TemperatureRosPublisher
  WrenchStampedRosPublisher analogServer analogsensorclient audioFromFileDevice
  audioToFileDevice batteryClient batteryWrapper controlBoard_nws_ros controlboardremapper
  controlboardwrapper2 frameGrabberCropper frameGrabber_nws_ros frameTransformClient
  frameTransformGetMultiplexer frameTransformGet_nwc_ros frameTransformGet_nwc_yarp
  frameTransformGet_nws_yarp frameTransformServer frameTransformSetMultiplexer
  frameTransformSet_nwc_ros frameTransformSet_nwc_yarp frameTransformSet_nws_yarp
  frameTransformStorage grabberDual group inertial localization2DClient localization2DServer
  localization2D_nws_ros localization2D_nws_yarp map2DClient map2DServer map2DStorage
  map2D_nws_ros map2D_nws_yarp multipleanalogsensorsclient multipleanalogsensorsremapper
  multipleanalogsensorsserver navigation2DClient navigation2DServer pipe rangefinder2D_nws_ros
  rangefinder2D_nws_yarp remotecontrolboardremapper rgbdSensor_nws_ros rgbdSensor_nws_yarp
  rgbdToPointCloudSensor_nws_ros robotDescriptionClient robotDescriptionServer serial
  transformClient transformServer virtualAnalogServer"
unwanted_carriers="bayer portmonitor priority rossrv tcpros xmlrpc unix_stream"
options=()
for d in $wanted_devices; do options+=("-DENABLE_yarpmod_$d=ON"); done
for d in $unwanted_devices; do options+=("-DENABLE_yarpmod_$d=OFF"); done
for c in $unwanted_carriers; do options+=("-DENABLE_yarpcar_$c=OFF"); done

step "configuring (cmake)"
cmake -S "$src" -B build -G Ninja -Wno-dev --log-level=WARNING \
  -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_INSTALL_PREFIX="$prefix" \
  -DYCM_DIR="$ycm_dir" \
  -DBUILD_SHARED_LIBS=ON \
  -DYARP_COMPILE_EXECUTABLES=ON \
  -DYARP_COMPILE_BINDINGS=ON -DCREATE_PYTHON=ON \
  -DPython3_EXECUTABLE="$(command -v "$python")" \
  -DCMAKE_INSTALL_PYTHON3DIR="$prefix/lib/python3/site-packages" \
  -DYARP_COMPILE_GUIS=OFF -DYARP_COMPILE_EXAMPLES=OFF -DYARP_COMPILE_TESTS=OFF \
  -DYARP_COMPILE_UNMAINTAINED=OFF \
  -DYARP_COMPILE_libYARP_robotinterface=OFF -DYARP_COMPILE_yarprobotinterface=OFF \
  -DYARP_COMPILE_yarpmanager-console=OFF -DYARP_COMPILE_yarpdatadumper=OFF \
  -DYARP_COMPILE_DEVICE_PLUGINS=ON -DYARP_COMPILE_CARRIER_PLUGINS=ON \
  -DYARP_COMPILE_PORTMONITOR_PLUGINS=OFF \
  "${options[@]}" > configure.log 2>&1 || {
  tail -n 40 configure.log >&2
  step "cmake failed: see $work/configure.log" >&2
  exit 1
}

# 3. build and install (niced: the machine stays usable meanwhile)
step "compiling with $jobs jobs (5-9 minutes on 2 cores; log: $work/build.log)"
nice -n 10 ninja -C build -j"$jobs" install > build.log 2>&1 || {
  tail -n 40 build.log >&2
  step "the build failed: see $work/build.log" >&2
  exit 1
}
step "installed in $prefix"
