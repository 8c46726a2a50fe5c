"""What the robot side's pytest files share."""
import socket


def free_udp_ports(n):
    """n distinct free UDP ports on 127.0.0.1 (bound together, then released)."""
    sockets = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(n)]
    for s in sockets:
        s.bind(("127.0.0.1", 0))
    ports = [s.getsockname()[1] for s in sockets]
    for s in sockets:
        s.close()
    return ports


def held_up_ms(robot_log, emulator_stats, cycle_ms):
    """The longest hold-up of either process in a robot + emulator run: the emulator's lag behind
    the wall clock (its statistics' max_lag_ms), or a gap between the robot's answers to one arm
    (its log's rows, with t and arm) beyond the cycle."""
    gaps = [emulator_stats["max_lag_ms"]]
    for arm in (0, 1):
        times = [float(r["t"]) for r in robot_log if int(float(r["arm"])) == arm]
        gaps += [1e3 * (b - a) - cycle_ms for a, b in zip(times, times[1:])]
    return max(gaps)
