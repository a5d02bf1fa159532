#!/usr/bin/env python3
"""A Foxglove WebSocket client for tests/foxglove_bridge.rs: speaks the protocol
(foxglove/ws-protocol's v1 spec) against `rigsim bridge foxglove`. The subprotocol is
`foxglove.sdk.v1`, the name the Foxglove SDK's server accepts (it refuses the protocol's
older name `foxglove.websocket.v1`, identical in content; the mode `old-name` shows it).

Modes (each prints one line per fact, `WORD JSON`, for the Rust test to check):
  subscribe  receive serverInfo and advertise, check the topic's schema is a JSON Schema
             (draft 2020-12), subscribe, decode binary messageData (opcode 1, subscription id,
             timestamp, payload), validate each message against the schema and print it;
             `--count N` stops after N messages; `--seconds S` counts for S seconds instead
             (printing the count, validating the first 20).
  publish    try to publish: advertise a client channel and send client message data
             (opcode 1, channel id, payload); print the server's status replies.
  stall      a raw socket (no WebSocket library, a small receive buffer) that subscribes and
             then reads nothing for `--seconds S`; afterwards reads until the header's seq
             jumps by 100 or more (messages the server dropped for it) or `--count N` messages,
             and prints the largest jump.
  old-name   offer only `foxglove.websocket.v1` and print how the server answers.
"""

import argparse
import asyncio
import base64
import json
import os
import socket
import struct
import sys
import time

SUBPROTOCOL = "foxglove.sdk.v1"
OLD_SUBPROTOCOL = "foxglove.websocket.v1"


def out(word, value):
    print(word, json.dumps(value, separators=(",", ":")), flush=True)


def message_data(frame):
    """Server messageData: opcode 0x01, u32 subscription id, u64 timestamp [ns], payload."""
    if len(frame) < 13 or frame[0] != 0x01:
        raise ValueError(f"not a messageData frame: {frame[:16]!r}")
    sub, ts = struct.unpack_from("<IQ", frame, 1)
    return sub, ts, frame[13:]


async def handshake(ws, topic):
    """serverInfo, then the advertisement of `topic`; prints both and returns the channel."""
    channels = {}
    while True:
        m = await ws.recv()
        if isinstance(m, bytes):
            continue
        j = json.loads(m)
        if j["op"] == "serverInfo":
            out("server", j)
        elif j["op"] == "advertise":
            for c in j["channels"]:
                channels[c["topic"]] = c
                out("channel", c)
        if topic is None or topic in channels:
            return channels.get(topic)


async def subscribe(args):
    import jsonschema
    import websockets

    async with websockets.connect(args.url, subprotocols=[SUBPROTOCOL], max_size=None) as ws:
        if ws.subprotocol != SUBPROTOCOL:
            sys.exit(f"server chose subprotocol {ws.subprotocol!r}")
        ch = await asyncio.wait_for(handshake(ws, args.topic), args.timeout)
        schema = json.loads(ch["schema"])
        validator_cls = jsonschema.validators.validator_for(schema)
        validator_cls.check_schema(schema)
        validator = validator_cls(schema)
        out("schema-valid", {"topic": ch["topic"], "validator": validator_cls.__name__})
        sub_id = 7
        await ws.send(json.dumps({"op": "subscribe",
                                  "subscriptions": [{"id": sub_id, "channelId": ch["id"]}]}))
        n, start = 0, None
        deadline = time.monotonic() + args.timeout
        while True:
            if args.seconds is not None and start is not None \
                    and time.monotonic() - start >= args.seconds:
                break
            if args.count is not None and n >= args.count:
                break
            if time.monotonic() > deadline:
                sys.exit(f"timed out after {n} messages")
            m = await asyncio.wait_for(ws.recv(), args.timeout)
            if not isinstance(m, bytes):
                continue
            sub, ts, payload = message_data(m)
            if sub != sub_id:
                sys.exit(f"messageData for subscription {sub}, expected {sub_id}")
            msg = json.loads(payload)
            if args.seconds is None or n < 20:  # a rate count validates a sample: 1 kHz is costly
                validator.validate(msg)
            if start is None:
                start = time.monotonic()
            n += 1
            if args.seconds is None:
                out("message", {"sub": sub, "ts": ts, "msg": msg})
        if args.seconds is not None:
            out("count", {"messages": n, "seconds": time.monotonic() - start})


async def publish(args):
    import websockets

    async with websockets.connect(args.url, subprotocols=[SUBPROTOCOL]) as ws:
        await asyncio.wait_for(handshake(ws, None), args.timeout)
        await ws.send(json.dumps({"op": "advertise", "channels": [
            {"id": 1, "topic": args.topic, "encoding": "json", "schemaName": "rigsim.FfbCommand"}]}))
        payload = json.dumps({"torque_nm": 20.0}).encode()
        for _ in range(5):
            await ws.send(struct.pack("<BI", 0x01, 1) + payload)
        out("sent", {"advertise": 1, "messages": 5})
        deadline = time.monotonic() + 2.0
        while time.monotonic() < deadline:
            try:
                m = await asyncio.wait_for(ws.recv(), deadline - time.monotonic())
            except asyncio.TimeoutError:
                break
            if isinstance(m, str):
                j = json.loads(m)
                if j["op"] == "status":
                    out("status", j)


async def old_name(args):
    import websockets

    try:
        async with websockets.connect(args.url, subprotocols=[OLD_SUBPROTOCOL]) as ws:
            out("accepted", {"subprotocol": ws.subprotocol})
    except websockets.exceptions.InvalidStatus as e:
        out("refused", {"status": e.response.status_code})


class RawClient:
    """A WebSocket client on a bare socket, so that "stops reading" means it: nothing reads
    the socket while it sleeps, and the receive buffer is small."""

    def __init__(self, url):
        host, port = url.removeprefix("ws://").rstrip("/").rsplit(":", 1)
        self.s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        self.s.connect((host, int(port)))
        key = base64.b64encode(os.urandom(16)).decode()
        self.s.sendall((f"GET / HTTP/1.1\r\nHost: {host}:{port}\r\nUpgrade: websocket\r\n"
                        f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                        f"Sec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: {SUBPROTOCOL}\r\n\r\n"
                        ).encode())
        self.buf = b""
        while b"\r\n\r\n" not in self.buf:
            self.buf += self._recv()
        head, self.buf = self.buf.split(b"\r\n\r\n", 1)
        if b" 101 " not in head.split(b"\r\n")[0]:
            sys.exit(f"handshake refused: {head!r}")

    def _recv(self):
        b = self.s.recv(65536)
        if not b:
            sys.exit("server closed the connection")
        return b

    def _need(self, n):
        while len(self.buf) < n:
            self.buf += self._recv()

    def frame(self):
        """(opcode, payload) of the next server frame (unmasked, unfragmented)."""
        self._need(2)
        op, ln = self.buf[0] & 0x0F, self.buf[1] & 0x7F
        at = 2
        if ln == 126:
            self._need(4)
            ln, at = struct.unpack_from(">H", self.buf, 2)[0], 4
        elif ln == 127:
            self._need(10)
            ln, at = struct.unpack_from(">Q", self.buf, 2)[0], 10
        self._need(at + ln)
        payload, self.buf = self.buf[at:at + ln], self.buf[at + ln:]
        return op, payload

    def send_text(self, text):
        data, mask = text.encode(), os.urandom(4)
        ln = len(data)
        head = bytes([0x81]) + (bytes([0x80 | ln]) if ln < 126 else
                                bytes([0x80 | 126]) + struct.pack(">H", ln))
        self.s.sendall(head + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(data)))


def stall(args):
    c = RawClient(args.url)
    channel = None
    while channel is None:
        op, p = c.frame()
        if op == 1:
            j = json.loads(p)
            if j["op"] == "advertise":
                channel = next((ch for ch in j["channels"] if ch["topic"] == args.topic), None)
    c.send_text(json.dumps({"op": "subscribe", "subscriptions": [{"id": 1, "channelId": channel["id"]}]}))
    # read one message, so the subscription is known to be live, then stop reading
    while True:
        op, p = c.frame()
        if op == 2:
            break
    out("stalling", {"seconds": args.seconds})
    time.sleep(args.seconds)
    # the socket's buffers hold the oldest messages, then come the newest the server kept;
    # read until a jump in seq shows the messages dropped between them, or `--count` messages
    seqs, largest, size = [], 0, 0
    while len(seqs) < args.count and largest < 100:
        op, p = c.frame()
        if op == 2:
            _, _, payload = message_data(p)
            size += len(payload)
            seqs.append(json.loads(payload)["header"]["seq"])
            if len(seqs) > 1:
                largest = max(largest, seqs[-1] - seqs[-2])
    out("after-stall", {"messages": len(seqs), "largest_seq_jump": largest, "first_seq": seqs[0],
                        "last_seq": seqs[-1], "mean_bytes": size // len(seqs)})


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=["subscribe", "publish", "stall", "old-name"])
    ap.add_argument("--url", required=True, help="ws://HOST:PORT")
    ap.add_argument("--topic", default="/vehicle/state")
    ap.add_argument("--count", type=int)
    ap.add_argument("--seconds", type=float)
    ap.add_argument("--timeout", type=float, default=20.0, help="for any one wait [s]")
    args = ap.parse_args()
    if args.mode == "subscribe":
        asyncio.run(subscribe(args))
    elif args.mode == "publish":
        asyncio.run(publish(args))
    elif args.mode == "old-name":
        asyncio.run(old_name(args))
    else:
        stall(args)


if __name__ == "__main__":
    main()
