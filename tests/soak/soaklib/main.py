"""main.py - pamhil-soak's entry: arguments, the DDS config, one soak, its
exit code."""
import os
import signal
import sys

from .cli import parse_args
from .common import EXIT_FAIL, EXIT_OK, EXIT_SKIP, EXIT_USAGE
from .netns import Netns
from .places import loopback_xml
from .soak import Soak


def main(argv, doc, places):
    a = parse_args(argv, doc, places)
    if a.netns:
        why = Netns.available()
        if why:
            print(f"pamhil-soak: --netns: {why}", file=sys.stderr)
            return EXIT_SKIP
    elif "CYCLONEDDS_URI" not in os.environ:
        xml = loopback_xml(places)
        if xml is None:
            print("pamhil-soak: CYCLONEDDS_URI is not set and no cyclonedds-loopback.xml was found: refusing to "
                  "run Cyclone DDS with its default config (it would multicast out of the machine)", file=sys.stderr)
            return EXIT_USAGE
        os.environ["CYCLONEDDS_URI"] = "file://" + xml
    soak = Soak(a)

    def on_signal(sig, frame):
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, on_signal)
    try:
        soak.run()
        return EXIT_OK
    except KeyboardInterrupt:
        print("pamhil-soak: interrupted", file=sys.stderr)
        return EXIT_FAIL
    except (RuntimeError, OSError) as e:
        print(f"pamhil-soak: {e}", file=sys.stderr)
        return EXIT_FAIL
    finally:
        soak.cleanup()

