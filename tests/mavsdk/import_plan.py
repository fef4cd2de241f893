"""Import a QGroundControl .plan with MAVSDK-Python (the native binding,
`mavsdk` >= 4, and `pymavlink`, both from PyPI), no vehicle software needed.

A GROUND_STATION Mavsdk listens on udpin://127.0.0.1:PORT; a pymavlink
heartbeat from udpout:127.0.0.1:PORT makes it see an autopilot; then
MissionRaw(system).import_qgroundcontrol_mission_from_string parses the file
with MAVSDK's own importer (mission_raw plugin, mission_import.cpp). Prints
one JSON line with the imported items' commands, or raises.

Usage: python3 import_plan.py FILE PORT
"""

import json
import sys
import threading
import time

from mavsdk import ComponentType, Configuration, Mavsdk
from mavsdk.plugins.mission_raw import MissionRaw
from pymavlink import mavutil


def heartbeat(port, stop):
    link = mavutil.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=1, source_component=1)
    while not stop.is_set():
        link.mav.heartbeat_send(mavutil.mavlink.MAV_TYPE_FIXED_WING, mavutil.mavlink.MAV_AUTOPILOT_PX4, 0, 0, 0)
        time.sleep(0.2)


def main(path, port):
    text = open(path).read()
    mavsdk = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
    result = mavsdk.add_any_connection(f"udpin://127.0.0.1:{port}")
    stop = threading.Event()
    threading.Thread(target=heartbeat, args=(port, stop), daemon=True).start()
    try:
        system = mavsdk.first_autopilot(10.0)
        if system is None:
            raise SystemExit(f"no autopilot heartbeat seen (connection: {result})")
        data = MissionRaw(system).import_qgroundcontrol_mission_from_string(text)
        items = [{"seq": i.seq, "command": i.command, "frame": i.frame} for i in data.mission_items]
        print(json.dumps({"items": items, "rally": len(data.rally_items), "fence": len(data.geofence_items)}))
    finally:
        stop.set()


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]))
