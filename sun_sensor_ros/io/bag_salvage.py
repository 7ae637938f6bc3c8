# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Recover the readable messages of a truncated or damaged rosbag2 storage file.

Used by :class:`sun_sensor_ros.io.bags.BagReader` when rosbags refuses a bag: a recorder
killed mid-write leaves an sqlite3 file shorter than its header claims, or an MCAP file
without its summary and end magic. These readers return every message that survives, in
write order; the caller still reports the bag as damaged.
"""

from pathlib import Path
import shutil
import tempfile
from typing import Any, Dict, Iterator, List, Optional, Sequence, Tuple

__all__ = ['salvage_reader']


class _SalvageConn:
    """The fields of a rosbags Connection that BagReader uses."""

    def __init__(self, cid: int, topic: str, msgtype: str, msgdef: str, digest: str) -> None:
        from rosbags.interfaces import MessageDefinition, MessageDefinitionFormat
        self.id = cid
        self.topic = topic
        self.msgtype = msgtype
        self.msgdef = MessageDefinition(MessageDefinitionFormat.MSG, msgdef)
        self.digest = digest
        self.msgcount = 0


# SQLite record serial types of integers: width in bytes (8 and 9 are the constants 0, 1).
_INT_WIDTH = {1: 1, 2: 2, 3: 3, 4: 4, 5: 6, 6: 8, 8: 0, 9: 0}


def _record_int(payload: bytes, pos: int, serial_type: int) -> Tuple[int, int]:
    if serial_type in (8, 9):
        return serial_type - 8, pos
    w = _INT_WIDTH[serial_type]
    return int.from_bytes(payload[pos:pos + w], 'big', signed=True), pos + w


class _SqliteSalvage:
    """Read the rows that survive in a truncated rosbag2 sqlite3 file.

    SQLite refuses a file shorter than its header says, and a B-tree whose interior pages
    were cut off cannot be walked. So the small tables (topics, message definitions, on the
    first pages) are read through SQLite from a private copy whose header no longer claims
    a size, and the messages are recovered by scanning every surviving table-leaf page for
    rows shaped like ``messages`` (NULL id alias, topic id, timestamp, blob), in rowid
    (insertion) order.
    """

    def __init__(self, path: Path) -> None:
        import sqlite3
        data = bytearray(path.read_bytes())
        if len(data) < 100 or not data.startswith(b'SQLite format 3\x00'):
            raise ValueError('not an sqlite3 file')
        self._page = int.from_bytes(data[16:18], 'big') or 65536
        self._usable = self._page - data[20]
        self._data = bytes(data)
        tmp = Path(tempfile.mkdtemp(prefix='sun_sensor_salvage_'))
        try:
            copy = tmp / path.name
            data[92:96] = ((int.from_bytes(data[92:96], 'big') + 1) & 0xFFFFFFFF).to_bytes(
                4, 'big')
            copy.write_bytes(bytes(data))
            db = sqlite3.connect(f'file:{copy}?mode=ro', uri=True)
            try:
                defs = {}
                try:
                    for typ, text, digest in db.execute(
                            'SELECT topic_type, encoded_message_definition, '
                            'type_description_hash FROM message_definitions'):
                        defs[typ] = (text, digest)
                except sqlite3.DatabaseError:
                    pass
                self.connections = [
                    _SalvageConn(cid, name, typ, *defs.get(typ, ('', '')))
                    for cid, name, typ in db.execute('SELECT id, name, type FROM topics')]
                self._messages_root = db.execute(
                    "SELECT rootpage FROM sqlite_master WHERE name = 'messages'").fetchone()[0]
            finally:
                db.close()
        finally:
            shutil.rmtree(tmp, ignore_errors=True)

    @staticmethod
    def _varint(buf: bytes, pos: int) -> Tuple[int, int]:
        v = 0
        for i in range(8):
            b = buf[pos + i]
            v = (v << 7) | (b & 0x7F)
            if b < 0x80:
                return v, pos + i + 1
        return (v << 8) | buf[pos + 8], pos + 9

    def _payload(self, page: bytes, pos: int, size: int) -> Optional[bytes]:
        u = self._usable
        x = u - 35
        if size <= x:
            return page[pos:pos + size]
        m = ((u - 12) * 32 // 255) - 23
        k = m + (size - m) % (u - 4)
        local = k if k <= x else m
        out = bytearray(page[pos:pos + local])
        nxt = int.from_bytes(page[pos + local:pos + local + 4], 'big')
        while len(out) < size and nxt:
            start = (nxt - 1) * self._page
            if start + self._page > len(self._data):
                return None  # overflow page cut off: the row is lost
            ov = self._data[start:start + self._page]
            nxt = int.from_bytes(ov[0:4], 'big')
            out += ov[4:4 + min(u - 4, size - len(out))]
        return bytes(out) if len(out) == size else None

    def _rows(self) -> List[Tuple[int, int, int, bytes]]:
        rows = []
        n_pages = len(self._data) // self._page
        for pg in range(2, n_pages + 1):
            page = self._data[(pg - 1) * self._page:pg * self._page]
            if page[0] != 0x0D:  # table leaf pages only
                continue
            n_cells = int.from_bytes(page[3:5], 'big')
            for c in range(n_cells):
                try:
                    ptr = int.from_bytes(page[8 + 2 * c:10 + 2 * c], 'big')
                    size, p = self._varint(page, ptr)
                    rowid, p = self._varint(page, p)
                    payload = self._payload(page, p, size)
                    if payload is None:
                        continue
                    hsize, q = self._varint(payload, 0)
                    types = []
                    while q < hsize:
                        t, q = self._varint(payload, q)
                        types.append(t)
                    # messages(id NULL alias, topic_id int, timestamp int, data blob)
                    if (len(types) != 4 or types[0] != 0 or types[1] not in _INT_WIDTH
                            or types[2] not in _INT_WIDTH or types[3] < 12 or types[3] % 2):
                        continue
                    q = hsize
                    cid, q = _record_int(payload, q, types[1])
                    t_ns, q = _record_int(payload, q, types[2])
                    blob = payload[q:q + (types[3] - 12) // 2]
                    rows.append((rowid, cid, t_ns, blob))
                except IndexError:
                    continue
        rows.sort()
        return rows

    def messages(self, connections: Sequence[Any]) -> Iterator[Tuple[Any, int, bytes]]:
        by_id = {c.id: c for c in connections}
        for _, cid, t_ns, data in self._rows():
            if cid in by_id:
                yield by_id[cid], t_ns, data

    def close(self) -> None:
        self._data = b''


class _McapSalvage:
    """Scan a truncated MCAP file record by record (schemas, channels, messages, chunks)."""

    def __init__(self, path: Path) -> None:
        self._data = path.read_bytes()
        if not self._data.startswith(b'\x89MCAP0\r\n'):
            raise ValueError('not an MCAP file')
        self._schemas: Dict[int, Tuple[str, str]] = {}
        self._channels: Dict[int, _SalvageConn] = {}
        self._records: List[Tuple[int, int, bytes]] = []
        self._error = ''
        try:
            self._scan(self._data, 8, len(self._data))
        except (ValueError, IndexError, KeyError) as exc:
            self._error = str(exc)
        self.connections = list(self._channels.values())

    @staticmethod
    def _string(buf: bytes, pos: int) -> Tuple[str, int]:
        n = int.from_bytes(buf[pos:pos + 4], 'little')
        if pos + 4 + n > len(buf):
            raise ValueError('string runs past the end')
        return buf[pos + 4:pos + 4 + n].decode('utf-8'), pos + 4 + n

    def _scan(self, buf: bytes, pos: int, end: int) -> None:
        while pos + 9 <= end:
            op = buf[pos]
            size = int.from_bytes(buf[pos + 1:pos + 9], 'little')
            body_at = pos + 9
            cut = body_at + size > end
            if cut and op != 0x06:
                raise ValueError(f'record 0x{op:02x} at byte {pos} is cut short')
            body = buf[body_at:min(body_at + size, end)]
            if op == 0x03:
                sid = int.from_bytes(body[0:2], 'little')
                name, p = self._string(body, 2)
                _, p = self._string(body, p)
                text, p = self._string(body, p)
                self._schemas[sid] = (name, text)
            elif op == 0x04:
                cid = int.from_bytes(body[0:2], 'little')
                sid = int.from_bytes(body[2:4], 'little')
                topic, p = self._string(body, 4)
                name, text = self._schemas.get(sid, ('', ''))
                self._channels[cid] = _SalvageConn(cid, topic, name, text, '')
            elif op == 0x05:
                cid = int.from_bytes(body[0:2], 'little')
                t_ns = int.from_bytes(body[6:14], 'little')
                self._records.append((cid, t_ns, bytes(body[22:])))
            elif op == 0x06:
                usize = int.from_bytes(body[16:24], 'little')
                comp, p = self._string(body, 28)
                csize = int.from_bytes(body[p:p + 8], 'little')
                payload = body[p + 8:p + 8 + csize]
                if cut:
                    # An uncompressed chunk cut short still holds whole message records.
                    if not comp:
                        self._scan(payload, 0, len(payload))
                    raise ValueError(f'chunk at byte {pos} is cut short')
                if comp == 'zstd':
                    from backports import zstd
                    payload = zstd.decompress(payload)
                elif comp:
                    raise ValueError(f"chunk compression '{comp}' not supported for salvage")
                if len(payload) != usize:
                    raise ValueError('chunk size mismatch')
                self._scan(payload, 0, len(payload))
            elif op == 0x0F:  # data end: the summary follows
                return
            pos = body_at + size

    def messages(self, connections: Sequence[Any]) -> Iterator[Tuple[Any, int, bytes]]:
        by_id = {c.id: c for c in connections}
        for cid, t_ns, data in self._records:
            if cid in by_id:
                yield by_id[cid], t_ns, data

    def close(self) -> None:
        self._records = []


def salvage_reader(target: Path) -> Optional[Any]:
    """Return a salvage reader for a damaged storage file, or None if nothing is readable."""
    files = [target] if target.is_file() else sorted(
        list(target.glob('*.db3')) + list(target.glob('*.mcap')))
    if len(files) != 1:
        return None
    try:
        if files[0].suffix == '.db3':
            reader: Any = _SqliteSalvage(files[0])
        elif files[0].suffix == '.mcap':
            reader = _McapSalvage(files[0])
        else:
            return None
    except Exception:  # nothing recoverable: the caller reports the original error
        return None
    if not reader.connections:
        reader.close()
        return None
    return reader
