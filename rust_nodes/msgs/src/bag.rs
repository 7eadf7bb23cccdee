//! Rosbag v2.0 files: `BagWriter` writes uncompressed, indexed bags that `rosbag info`,
//! `rosbag play`, python's rosbag and the `rosbag` crate read; `read_messages` reads any
//! v2.0 bag (uncompressed or bz2/lz4 as the crate supports) after checking it is complete.
//!
//! Written by hand because the `rosbag` crate only reads. Format: <http://wiki.ros.org/Bags/Format/2.0>.
use anyhow::{bail, Context, Result};
use rosrust::Message;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Seek, SeekFrom, Write};
use std::path::Path;

const OP_MSG_DATA: u8 = 0x02;
const OP_BAG_HEADER: u8 = 0x03;
const OP_INDEX_DATA: u8 = 0x04;
const OP_CHUNK: u8 = 0x05;
const OP_CHUNK_INFO: u8 = 0x06;
const OP_CONNECTION: u8 = 0x07;
const BAG_HEADER_LEN: usize = 4096;

fn field(buf: &mut Vec<u8>, name: &str, value: &[u8]) {
    buf.extend_from_slice(&((name.len() + 1 + value.len()) as u32).to_le_bytes());
    buf.extend_from_slice(name.as_bytes());
    buf.push(b'=');
    buf.extend_from_slice(value);
}

fn time_bytes(ns: u64) -> [u8; 8] {
    let mut b = [0u8; 8];
    b[..4].copy_from_slice(&((ns / 1_000_000_000) as u32).to_le_bytes());
    b[4..].copy_from_slice(&((ns % 1_000_000_000) as u32).to_le_bytes());
    b
}

fn record(out: &mut Vec<u8>, header: &[u8], data: &[u8]) {
    out.extend_from_slice(&(header.len() as u32).to_le_bytes());
    out.extend_from_slice(header);
    out.extend_from_slice(&(data.len() as u32).to_le_bytes());
    out.extend_from_slice(data);
}

struct Conn {
    id: u32,
    topic: String,
    msg_type: String,
    md5: String,
    definition: String,
    latching: bool,
}

impl Conn {
    fn record(&self) -> Vec<u8> {
        let mut h = Vec::new();
        field(&mut h, "op", &[OP_CONNECTION]);
        field(&mut h, "conn", &self.id.to_le_bytes());
        field(&mut h, "topic", self.topic.as_bytes());
        let mut d = Vec::new();
        field(&mut d, "topic", self.topic.as_bytes());
        field(&mut d, "type", self.msg_type.as_bytes());
        field(&mut d, "md5sum", self.md5.as_bytes());
        field(&mut d, "message_definition", self.definition.as_bytes());
        field(&mut d, "callerid", b"/snow_sim");
        field(&mut d, "latching", if self.latching { b"1" } else { b"0" });
        let mut out = Vec::new();
        record(&mut out, &h, &d);
        out
    }
}

struct ChunkInfo {
    pos: u64,
    start: u64,
    end: u64,
    counts: BTreeMap<u32, u32>,
}

/// Writes a bag; messages must come in non-decreasing time per connection for `rosbag play`
/// to play them in order (it sorts by time across connections through the index).
pub struct BagWriter {
    file: BufWriter<File>,
    pos: u64,
    conns: Vec<Conn>,
    by_topic: BTreeMap<String, u32>,
    chunk: Vec<u8>,
    chunk_index: BTreeMap<u32, Vec<(u64, u32)>>,
    chunk_start: u64,
    chunk_end: u64,
    chunk_conns_written: Vec<bool>,
    chunks: Vec<ChunkInfo>,
    chunk_threshold: usize,
}

impl BagWriter {
    pub fn create(path: &Path) -> Result<Self> {
        if let Some(d) = path.parent() {
            std::fs::create_dir_all(d).ok();
        }
        let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
        let mut w = BagWriter {
            file: BufWriter::new(file),
            pos: 0,
            conns: Vec::new(),
            by_topic: BTreeMap::new(),
            chunk: Vec::new(),
            chunk_index: BTreeMap::new(),
            chunk_start: u64::MAX,
            chunk_end: 0,
            chunk_conns_written: Vec::new(),
            chunks: Vec::new(),
            chunk_threshold: 768 * 1024,
        };
        w.write_raw(b"#ROSBAG V2.0\n")?;
        let placeholder = w.bag_header(0, 0, 0);
        w.write_raw(&placeholder)?;
        Ok(w)
    }

    fn bag_header(&self, index_pos: u64, conn_count: u32, chunk_count: u32) -> Vec<u8> {
        let mut h = Vec::new();
        field(&mut h, "op", &[OP_BAG_HEADER]);
        field(&mut h, "index_pos", &index_pos.to_le_bytes());
        field(&mut h, "conn_count", &conn_count.to_le_bytes());
        field(&mut h, "chunk_count", &chunk_count.to_le_bytes());
        // header record padded with spaces to 4096 bytes in all, as rosbag does
        let pad = BAG_HEADER_LEN - 4 - h.len() - 4;
        let mut out = Vec::new();
        record(&mut out, &h, &vec![b' '; pad]);
        out
    }

    fn write_raw(&mut self, b: &[u8]) -> Result<()> {
        self.file.write_all(b)?;
        self.pos += b.len() as u64;
        Ok(())
    }

    fn conn_id<T: Message>(&mut self, topic: &str, latching: bool) -> u32 {
        if let Some(&id) = self.by_topic.get(topic) {
            return id;
        }
        let id = self.conns.len() as u32;
        self.conns.push(Conn {
            id,
            topic: topic.to_string(),
            msg_type: T::msg_type(),
            md5: T::md5sum(),
            definition: T::msg_definition(),
            latching,
        });
        self.by_topic.insert(topic.to_string(), id);
        self.chunk_conns_written.push(false);
        id
    }

    /// Append one message at receive time `time_ns` (nanoseconds of ROS time).
    pub fn write<T: Message>(&mut self, topic: &str, time_ns: u64, msg: &T) -> Result<()> {
        self.write_opt(topic, time_ns, msg, false)
    }

    /// As `write`, marking the connection latched (as `rosbag record` does for latched topics).
    pub fn write_latched<T: Message>(&mut self, topic: &str, time_ns: u64, msg: &T) -> Result<()> {
        self.write_opt(topic, time_ns, msg, true)
    }

    fn write_opt<T: Message>(&mut self, topic: &str, time_ns: u64, msg: &T, latching: bool) -> Result<()> {
        let id = self.conn_id::<T>(topic, latching);
        if !self.chunk_conns_written[id as usize] {
            let rec = self.conns[id as usize].record();
            self.chunk.extend_from_slice(&rec);
            self.chunk_conns_written[id as usize] = true;
        }
        let offset = self.chunk.len() as u32;
        let mut h = Vec::new();
        field(&mut h, "op", &[OP_MSG_DATA]);
        field(&mut h, "conn", &id.to_le_bytes());
        field(&mut h, "time", &time_bytes(time_ns));
        // plain ROS serialisation: RosMsg::encode_vec would add a 4-byte length prefix
        let mut data = Vec::with_capacity(256);
        msg.encode(&mut data)?;
        record(&mut self.chunk, &h, &data);
        self.chunk_index.entry(id).or_default().push((time_ns, offset));
        self.chunk_start = self.chunk_start.min(time_ns);
        self.chunk_end = self.chunk_end.max(time_ns);
        if self.chunk.len() >= self.chunk_threshold {
            self.flush_chunk()?;
        }
        Ok(())
    }

    fn flush_chunk(&mut self) -> Result<()> {
        if self.chunk.is_empty() {
            return Ok(());
        }
        let chunk_pos = self.pos;
        let mut h = Vec::new();
        field(&mut h, "op", &[OP_CHUNK]);
        field(&mut h, "compression", b"none");
        field(&mut h, "size", &(self.chunk.len() as u32).to_le_bytes());
        let mut out = Vec::new();
        record(&mut out, &h, &self.chunk);
        let mut counts = BTreeMap::new();
        for (conn, entries) in &self.chunk_index {
            let mut ih = Vec::new();
            field(&mut ih, "op", &[OP_INDEX_DATA]);
            field(&mut ih, "ver", &1u32.to_le_bytes());
            field(&mut ih, "conn", &conn.to_le_bytes());
            field(&mut ih, "count", &(entries.len() as u32).to_le_bytes());
            let mut d = Vec::with_capacity(entries.len() * 12);
            for (t, off) in entries {
                d.extend_from_slice(&time_bytes(*t));
                d.extend_from_slice(&off.to_le_bytes());
            }
            record(&mut out, &ih, &d);
            counts.insert(*conn, entries.len() as u32);
        }
        self.write_raw(&out)?;
        self.chunks.push(ChunkInfo { pos: chunk_pos, start: self.chunk_start, end: self.chunk_end, counts });
        self.chunk.clear();
        self.chunk_index.clear();
        self.chunk_start = u64::MAX;
        self.chunk_end = 0;
        self.chunk_conns_written.iter_mut().for_each(|w| *w = false);
        Ok(())
    }

    /// Write the index and the final header. A bag not finished is unindexed (as an interrupted
    /// `rosbag record`), and readers reject it.
    pub fn finish(mut self) -> Result<()> {
        self.flush_chunk()?;
        let index_pos = self.pos;
        let mut out = Vec::new();
        for c in &self.conns {
            out.extend_from_slice(&c.record());
        }
        for ci in &self.chunks {
            let mut h = Vec::new();
            field(&mut h, "op", &[OP_CHUNK_INFO]);
            field(&mut h, "ver", &1u32.to_le_bytes());
            field(&mut h, "chunk_pos", &ci.pos.to_le_bytes());
            field(&mut h, "start_time", &time_bytes(ci.start));
            field(&mut h, "end_time", &time_bytes(ci.end));
            field(&mut h, "count", &(ci.counts.len() as u32).to_le_bytes());
            let mut d = Vec::new();
            for (conn, n) in &ci.counts {
                d.extend_from_slice(&conn.to_le_bytes());
                d.extend_from_slice(&n.to_le_bytes());
            }
            record(&mut out, &h, &d);
        }
        self.write_raw(&out)?;
        let header = self.bag_header(index_pos, self.conns.len() as u32, self.chunks.len() as u32);
        self.file.seek(SeekFrom::Start(13))?;
        self.file.write_all(&header)?;
        self.file.flush()?;
        Ok(())
    }
}

/// One message of a bag: topic, type, receive time and the serialized bytes.
#[derive(Clone, Debug, PartialEq)]
pub struct BagMessage {
    pub topic: String,
    pub msg_type: String,
    pub time_ns: u64,
    pub data: Vec<u8>,
}

impl BagMessage {
    pub fn decode<T: Message>(&self) -> Result<T> {
        if self.msg_type != T::msg_type() {
            bail!("{} carries {}, not {}", self.topic, self.msg_type, T::msg_type());
        }
        // bag payloads carry no length prefix (unlike RosMsg::decode_slice's input)
        let mut cur = std::io::Cursor::new(&self.data[..]);
        let m = T::decode(&mut cur).with_context(|| format!("decoding {} on {}", self.msg_type, self.topic))?;
        if cur.position() as usize != self.data.len() {
            bail!("{} on {}: {} trailing bytes after the message", self.msg_type, self.topic, self.data.len() - cur.position() as usize);
        }
        Ok(m)
    }
}

/// Check the bag header before handing the file to the `rosbag` crate (which would panic on a
/// truncated or unindexed bag): the index position must lie inside the file.
fn check_complete(path: &Path) -> Result<()> {
    use std::io::Read;
    // only the version line and the bag header record are read here (the rosbag crate maps
    // the whole file afterwards)
    let mut file = File::open(path).with_context(|| format!("reading {}", path.display()))?;
    let file_len = file.metadata()?.len();
    let mut start = [0u8; 17];
    if file.read_exact(&mut start).is_err() || &start[..13] != b"#ROSBAG V2.0\n" {
        bail!("{}: not a rosbag v2.0 file", path.display());
    }
    let hlen = u32::from_le_bytes(start[13..17].try_into().unwrap()) as usize;
    if 17 + hlen as u64 > file_len {
        bail!("{}: truncated bag header", path.display());
    }
    let mut header = vec![0u8; hlen];
    file.read_exact(&mut header).ok().context("truncated bag header")?;
    let mut i = 0;
    let mut index_pos = None;
    while i + 4 <= header.len() {
        let flen = u32::from_le_bytes(header[i..i + 4].try_into().unwrap()) as usize;
        let f = header.get(i + 4..i + 4 + flen).context("corrupt bag header")?;
        if let Some(v) = f.strip_prefix(b"index_pos=") {
            index_pos = Some(u64::from_le_bytes(v.try_into().context("bad index_pos")?));
        }
        i += 4 + flen;
    }
    match index_pos {
        Some(p) if p >= 13 + 4096 && p <= file_len => Ok(()),
        Some(_) => bail!(
            "{}: bag is truncated or was never closed (index missing); try `rosbag reindex`",
            path.display()
        ),
        None => bail!("{}: bag header has no index_pos", path.display()),
    }
}

/// All messages of a bag in file order (chunk by chunk), optionally only some topics.
pub fn read_messages(path: &Path, topics: Option<&[&str]>) -> Result<Vec<BagMessage>> {
    use rosbag::{ChunkRecord, MessageRecord, RosBag};
    check_complete(path)?;
    let bag = RosBag::new(path).with_context(|| format!("opening {}", path.display()))?;
    // the index section must be whole too (a cut there leaves the chunks readable)
    let mut chunk_infos = 0u32;
    for rec in bag.index_records() {
        match rec {
            Ok(rosbag::IndexRecord::ChunkInfo(_)) => chunk_infos += 1,
            Ok(_) => {}
            Err(e) => bail!("{}: bag is truncated or corrupt in its index ({e}); try `rosbag reindex`", path.display()),
        }
    }
    if chunk_infos != bag.get_chunk_count() {
        bail!("{}: bag is truncated: index lists {chunk_infos} of {} chunks", path.display(), bag.get_chunk_count());
    }
    let mut conns: BTreeMap<u32, (String, String)> = BTreeMap::new();
    let mut out = Vec::new();
    for rec in bag.chunk_records() {
        let rec = rec.with_context(|| format!("{}: corrupt chunk", path.display()))?;
        if let ChunkRecord::Chunk(chunk) = rec {
            for m in chunk.messages() {
                match m.with_context(|| format!("{}: corrupt message record", path.display()))? {
                    MessageRecord::Connection(c) => {
                        conns.insert(c.id, (c.topic.to_string(), c.tp.to_string()));
                    }
                    MessageRecord::MessageData(d) => {
                        let (topic, tp) = conns.get(&d.conn_id).context("message before its connection")?;
                        if topics.map_or(true, |t| t.contains(&topic.as_str())) {
                            out.push(BagMessage {
                                topic: topic.clone(),
                                msg_type: tp.clone(),
                                time_ns: d.time,
                                data: d.data.to_vec(),
                            });
                        }
                    }
                }
            }
        }
    }
    Ok(out)
}

/// Messages of one topic decoded as `T`, with their receive times.
pub fn read_topic<T: Message>(path: &Path, topic: &str) -> Result<Vec<(u64, T)>> {
    read_messages(path, Some(&[topic]))?
        .into_iter()
        .map(|m| Ok((m.time_ns, m.decode::<T>()?)))
        .collect()
}
