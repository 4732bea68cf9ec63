"""`usvuav-bag reindex BAG`: a bag whose recorder died (SIGKILL, power loss) made whole again, as
`ros2 bag reindex` does: the MCAP file read through from its start, every record that reached the
disk whole kept, then written again with its summary (the chunk index the readers seek with) and
the bag's metadata.yaml.

What a killed recorder leaves is an MCAP file without its summary, footer and end magic (rosbags and
Foxglove refuse it: "File end magic is invalid") and no metadata.yaml. Its data section is a run of
records: ``opcode (1 byte) | length (uint64 LE) | body``. Each one whose body is on the disk to its
last byte is kept; the first one cut short ends the reading. A chunk cut short (the recorder was
killed while writing it) still gives the whole records inside it when it is uncompressed (ours are:
rosbags writes uncompressed chunks); a compressed one cut short is lost. What the recorder still held
in memory (its open chunk, up to 1 MiB: about 40 s of a paper mission, docs/performance.md) never
reached the disk.

The records are parsed by the ``mcap`` package's record classes; the new file is written by the same
rosbags writer that records a run, so what reads a run's bag reads a reindexed one.
"""

from __future__ import annotations

import io
import mmap
import os
import shutil
import struct
from pathlib import Path

from usvuav_sim.bag.info import BagError

MAGIC = b"\x89MCAP0\r\n"
_HEAD = struct.Struct("<BQ")  # opcode, length of the body
# opcodes (MCAP specification)
SCHEMA, CHANNEL, MESSAGE, CHUNK, DATA_END, FOOTER = 0x03, 0x04, 0x05, 0x06, 0x0F, 0x02
_CHUNK_HEAD = struct.Struct("<QQQI")  # message start, message end, uncompressed size, uncompressed crc


def mcap_file(bag) -> Path:
    """The one .mcap file of bag directory ``bag`` (or ``bag`` itself, a .mcap file)."""
    p = Path(bag)
    if p.is_file() and p.suffix == ".mcap":
        return p
    if not p.is_dir():
        raise BagError(f"{p}: no such bag directory")
    files = sorted(f for f in p.iterdir() if f.suffix == ".mcap")
    if len(files) != 1:
        raise BagError(f"{p}: {len(files)} .mcap files, reindex takes a bag of one (a sqlite3 bag needs none)")
    return files[0]


def is_whole(bag) -> bool:
    """Whether ``bag`` is a directory with its metadata.yaml and an MCAP file that ends with the end
    magic (what a recorder that closed its bag leaves)."""
    p = Path(bag)
    if not (p.is_dir() and (p / "metadata.yaml").is_file()):
        return False
    f = mcap_file(p)
    with open(f, "rb") as fh:
        fh.seek(max(f.stat().st_size - len(MAGIC), 0))
        return fh.read() == MAGIC


def _whole_records(buf, start: int, stop: int):
    """(opcode, body start, body end) of each record of ``buf[start:stop]`` that is there to its last
    byte, in order; the second value returned is where the first record cut short begins (stop when
    none is)."""
    pos, out = start, []
    while pos + _HEAD.size <= stop:
        op, length = _HEAD.unpack_from(buf, pos)
        end = pos + _HEAD.size + length
        if end > stop:
            break
        out.append((op, pos + _HEAD.size, end))
        pos = end
    return out, pos


def _parse(op: int, body: bytes):
    from mcap.data_stream import ReadDataStream
    from mcap.records import Channel, Message, Schema

    stream = ReadDataStream(io.BytesIO(body))
    if op == SCHEMA:
        return Schema.read(stream)
    if op == CHANNEL:
        return Channel.read(stream)
    return Message.read(stream, len(body))


def _chunk_records(buf, body_start: int, body_end: int, whole: bool):
    """The whole Schema, Channel and Message records of the chunk whose body is
    ``buf[body_start:body_end]`` (``whole``: the chunk record itself is complete)."""
    from mcap.data_stream import ReadDataStream
    from mcap.records import Chunk
    from mcap.stream_reader import get_chunk_data_stream

    pos = body_start + _CHUNK_HEAD.size
    if pos + 4 > body_end:
        return []
    (n,) = struct.unpack_from("<I", buf, pos)
    compression = bytes(buf[pos + 4 : pos + 4 + n]).decode()
    data_start = pos + 4 + n + 8
    if compression:
        if not whole:
            return []  # a compressed chunk cut short cannot be decompressed
        chunk = Chunk.read(ReadDataStream(io.BytesIO(buf[body_start:body_end])))
        stream, size = get_chunk_data_stream(chunk)
        data = stream.read(size)
        recs, _ = _whole_records(data, 0, len(data))
        return [_parse(op, data[a:b]) for op, a, b in recs if op in (SCHEMA, CHANNEL, MESSAGE)]
    if data_start > body_end:
        return []
    (size,) = struct.unpack_from("<Q", buf, data_start - 8)
    recs, _ = _whole_records(buf, data_start, min(data_start + size, body_end))
    return [_parse(op, bytes(buf[a:b])) for op, a, b in recs if op in (SCHEMA, CHANNEL, MESSAGE)]


def read_through(path):
    """The Schema, Channel and Message records of MCAP file ``path`` that reached the disk whole, in
    file order, and how many bytes were left unread after the last whole record (0 for a whole file)."""
    path = Path(path)
    size = path.stat().st_size
    if size < len(MAGIC):
        raise BagError(f"{path}: {size} bytes, not an MCAP file")
    with open(path, "rb") as fh, mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ) as buf:
        if buf[: len(MAGIC)] != MAGIC:
            raise BagError(f"{path}: not an MCAP file (no magic at its start)")
        out, pos = [], len(MAGIC)
        while True:
            recs, cut = _whole_records(buf, pos, size)
            for op, a, b in recs:
                if op in (DATA_END, FOOTER):  # the data section ends: the file was closed
                    return out, 0
                if op == CHUNK:
                    out += _chunk_records(buf, a, b, whole=True)
                elif op in (SCHEMA, CHANNEL, MESSAGE):
                    out.append(_parse(op, bytes(buf[a:b])))
            if cut + _HEAD.size <= size and buf[cut] == CHUNK:  # a chunk cut short: its whole records
                out += _chunk_records(buf, cut + _HEAD.size, size, whole=False)
            return out, size - cut


def reindex(bag) -> dict:
    """Make ``bag`` (a directory with one .mcap file) whole: every record of its MCAP file that reached
    the disk written again, with the summary and metadata.yaml. The original file is replaced only once
    the new bag is closed. Returns {messages, topics: {topic: count}, end_ns, unread_bytes}."""
    from mcap.records import Channel, Schema
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.rosbag2.metadata import parse_qos
    from rosbags.typesys import Stores, get_typestore
    from rosbags.typesys.msg import get_types_from_msg

    bag = Path(bag)
    if bag.is_file():
        raise BagError(f"{bag}: reindex takes the bag directory (the one that holds {bag.name})")
    src = mcap_file(bag)
    records, unread = read_through(src)
    work = bag.parent / f".{bag.name}.reindex"
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir()
    out_dir = work / bag.name
    store = get_typestore(Stores.ROS2_JAZZY)
    schemas, conns, counts, end_ns, n = {}, {}, {}, 0, 0
    writer = Writer(out_dir, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    try:
        for rec in records:
            if isinstance(rec, Schema):
                schemas[rec.id] = rec
            elif isinstance(rec, Channel):
                schema = schemas.get(rec.schema_id)
                if schema is None:
                    continue  # a channel without a schema: its type cannot be written
                if schema.name not in store.fielddefs:  # a type of someone else's: from its definition
                    store.register(get_types_from_msg(schema.data.decode(), schema.name))
                conns[rec.id] = writer.add_connection(
                    rec.topic,
                    schema.name,
                    typestore=store,
                    serialization_format=rec.message_encoding,
                    offered_qos_profiles=parse_qos(rec.metadata.get("offered_qos_profiles", "")) or (),
                )
            elif rec.channel_id in conns:
                conn = conns[rec.channel_id]
                writer.write(conn, rec.log_time, rec.data)
                counts[conn.topic] = counts.get(conn.topic, 0) + 1
                end_ns, n = max(end_ns, rec.log_time), n + 1
    finally:
        writer.close()
    new = out_dir / f"{bag.name}.mcap"
    os.replace(new, bag / new.name)  # the whole file takes the truncated one's place ...
    if src.name != new.name:
        src.unlink()
    os.replace(out_dir / "metadata.yaml", bag / "metadata.yaml")  # ... and then the bag is whole
    shutil.rmtree(work, ignore_errors=True)
    return {"messages": n, "topics": counts, "end_ns": end_ns, "unread_bytes": unread}
