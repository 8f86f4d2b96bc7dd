#!/usr/bin/env python3
"""A network's faults between two links, for the multi-host test when the kernel has no netem qdisc.

  impair_relay.py --side 10.77.0.254 --side 10.77.1.254 --port 7667 --port 7668 [--loss 0.01 --delay-ms 5 --jitter-ms 3]

Forwards the LCM multicast datagrams (group 239.255.76.67, the given ports) that arrive on one side's link to the
other side's link, both ways, like a switch would — but drops each with probability --loss, holds each for
--delay-ms plus a uniform 0 … --jitter-ms (datagrams then overtake one another: reordering) and sends with ttl=1.
Its own datagrams never come back to it (multicast loop off; sources that are its own addresses are ignored).
Seeded (--seed). On SIGINT/SIGTERM it prints one JSON line of counts per direction and exits 0:
{"a->b": {"in": N, "dropped": N, "out": N, "reordered": N}, "b->a": {...}} (reordered: sent after a datagram that
arrived later). Runs only inside scripts/netns-run (a private namespace), like everything that sends multicast.
"""
import argparse
import heapq
import json
import os
import random
import select
import signal
import socket
import struct
import sys
import time

GROUP = "239.255.76.67"
IP_MULTICAST_ALL = 49  # linux/in.h: 0 = deliver only the groups this socket joined, on the interface it joined


def receiver(addr, port):
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4 << 20)
    s.setsockopt(socket.IPPROTO_IP, IP_MULTICAST_ALL, 0)
    s.bind((GROUP, port))
    s.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP, struct.pack("4s4s", socket.inet_aton(GROUP),
                                                                           socket.inet_aton(addr)))
    s.setblocking(False)
    return s


def sender(addr):
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
    s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_IF, socket.inet_aton(addr))
    s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 1)
    s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_LOOP, 0)
    s.bind((addr, 0))
    return s


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--side", action="append", required=True, help="the relay's address on a link (twice)")
    ap.add_argument("--port", action="append", type=int, required=True)
    ap.add_argument("--loss", type=float, default=0.01)
    ap.add_argument("--delay-ms", type=float, default=5.0)
    ap.add_argument("--jitter-ms", type=float, default=3.0)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    if os.environ.get("STEWART_IN_NETNS") != "1" or len(a.side) != 2:
        print("impair_relay: two --side addresses, inside scripts/netns-run", file=sys.stderr)
        return 2
    rng = random.Random(a.seed)
    names = ("a->b", "b->a")
    stats = {n: {"in": 0, "dropped": 0, "out": 0, "reordered": 0} for n in names}
    own = set(a.side)
    rx = {}  # socket -> (direction index, port)
    for side_index, addr in enumerate(a.side):
        for port in a.port:
            rx[receiver(addr, port)] = (side_index, port)
    tx = [sender(addr) for addr in a.side]
    queue = []  # (due, arrival number, direction, port, data)
    arrivals = [0, 0]
    last_sent = [-1, -1]
    stop = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.append(1))
    while not stop:
        timeout = max(0.0, queue[0][0] - time.monotonic()) if queue else 0.2
        try:
            ready, _, _ = select.select(list(rx), [], [], timeout)
        except InterruptedError:
            continue
        now = time.monotonic()
        for s in ready:
            side_index, port = rx[s]
            while True:
                try:
                    data, src = s.recvfrom(65536)
                except BlockingIOError:
                    break
                if src[0] in own:
                    continue
                d = side_index  # arrived on side d: goes out on the other side
                stats[names[d]]["in"] += 1
                if rng.random() < a.loss:
                    stats[names[d]]["dropped"] += 1
                    continue
                due = now + (a.delay_ms + rng.uniform(0, a.jitter_ms)) / 1000
                heapq.heappush(queue, (due, arrivals[d], d, port, data))
                arrivals[d] += 1
        now = time.monotonic()
        while queue and queue[0][0] <= now:
            _, n, d, port, data = heapq.heappop(queue)
            if n < last_sent[d]:
                stats[names[d]]["reordered"] += 1
            last_sent[d] = max(last_sent[d], n)
            try:
                tx[1 - d].sendto(data, (GROUP, port))
                stats[names[d]]["out"] += 1
            except OSError:
                stats[names[d]]["dropped"] += 1
    print(json.dumps(stats), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
