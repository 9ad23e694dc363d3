#!/bin/bash
# gui_open_run.sh SOURCE_DIR RUN_DIR WORKDIR — the README's GUI line, as written, under Xvfb:
#   TABLETSIM_RUN=RUN viz/paraview --script=paraview_states/open_run.py
# with TABLETSIM_SCREENSHOT set so that open_run.py saves what the GUI shows; the ParaView GUI does
# not exit by itself, so it is stopped once the screenshot exists. The picture must show the run
# at max compression (bonds in the tablet view, the field and map panels not blank) and the GUI
# must have printed no Python error and no "Could not determine array range" (the Output
# Messages window would pop up). The GUI runs with a private HOME whose ParaView settings have
# the welcome dialog off (a user who ticked "do not show again"): a modal dialog waits for a
# click that Xvfb cannot give.
set -u
src=$1 run=$2 work=$3
rm -rf "$work" && mkdir -p "$work/home/.config/ParaView"
printf '[General]\nGeneralSettings.ShowWelcomeDialog=0\n' > "$work/home/.config/ParaView/ParaView5.11.0.ini"
cd "$src"
HOME="$work/home" TABLETSIM_RUN="$run" TABLETSIM_SCREENSHOT="$work/gui.png" \
    setsid xvfb-run -a -s "-screen 0 1920x1080x24 -noreset" viz/paraview \
    --script=paraview_states/open_run.py > "$work/gui.log" 2>&1 &
gui=$!
for _ in $(seq 1 240); do
    [ -s "$work/gui.png" ] && break
    kill -0 $gui 2> /dev/null || break
    sleep 1
done
sleep 2  # (the screenshot is written in one call; let it finish)
kill -- -$gui 2> /dev/null; wait $gui 2> /dev/null
status=0
[ -s "$work/gui.png" ] || { echo "FAIL: the GUI saved no screenshot in 240 s:"; tail -20 "$work/gui.log"; exit 1; }
if grep -n "Traceback\|Error:\|Could not determine array range" "$work/gui.log"; then
    echo "FAIL: the GUI printed the errors or warnings above"; status=1
fi
check="/usr/bin/python3 $src/tests/viz/check_png.py $work/gui.png --colormap inferno"
$check --region 0,0.2 --colormap-range 0.45,0.85 --min-colormap-fraction 0.001 || status=1
$check --region 0.34,0.67 --colormap-range 0.3,1 --min-colormap-fraction 0.05 || status=1
$check --region 0.67,1 --colormap-range 0.2,1 --min-colormap-fraction 0.05 || status=1
exit $status
