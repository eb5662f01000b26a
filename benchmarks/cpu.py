"""The CPU's name, printed with every benchmark figure (ratios differ between CPUs)."""

import platform
import subprocess


def cpu_name() -> str:
    """``lscpu``'s model name, else ``/proc/cpuinfo``'s, else ``platform.processor()``."""
    try:
        for line in subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout.splitlines():
            if line.startswith("Model name"):
                return line.split(":", 1)[1].strip()
    except (OSError, subprocess.CalledProcessError):
        pass
    try:
        with open("/proc/cpuinfo") as info:
            for line in info:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"
