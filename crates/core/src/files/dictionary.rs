//! Dictionary-encoded column chunks written from keys the caller already
//! holds: the node table's witnesses repeat in runs (neighbouring nodes
//! hold copies of one witness) and its status takes a handful of values,
//! so interning every row's value again, as the Parquet crate's column
//! writer does, costs more than the rest of the row. The chunk is a
//! dictionary page (PLAIN values) and data pages (format v1: definition
//! levels when the column is nullable, then the keys, both in the
//! RLE/bit-packed hybrid), Snappy-compressed, with min/max statistics and
//! an offset index, as the crate's own writer makes them.

use std::collections::HashMap;

use bytes::Bytes;
use parquet::basic::{Compression, Encoding};
use parquet::column::page::{CompressedPage, Page, PageWriter};
use parquet::column::writer::ColumnCloseResult;
use parquet::errors::{ParquetError, Result as ParquetResult};
use parquet::file::metadata::{ColumnChunkMetaData, OffsetIndexBuilder};
use parquet::file::properties::WriterPropertiesPtr;
use parquet::file::statistics::Statistics;
use parquet::file::writer::{SerializedPageWriter, TrackedWrite};
use parquet::schema::types::ColumnDescPtr;

/// The key of a null row.
pub(crate) const NULL_KEY: u32 = u32::MAX;

/// Rows per data page.
const PAGE_ROWS: usize = 1 << 17;

/// A column chunk as its distinct values and each row's key into them
/// ([`NULL_KEY`]: null, in a nullable column only).
pub(crate) struct Keyed {
    /// The distinct values, each once.
    pub values: Dictionary,
    /// One key per row.
    pub keys: Vec<u32>,
}

/// The distinct values of a [`Keyed`] chunk, in the column's physical
/// type; each is some row's.
pub(crate) enum Dictionary {
    /// DOUBLE.
    Double(Vec<f64>),
    /// BYTE_ARRAY (UTF-8).
    Text(Vec<&'static str>),
}

/// A DOUBLE column built row by row as a [`Keyed`] chunk: each value's key
/// in the order the values first appear, the last value's key kept, so a
/// run of one value is looked up once.
#[derive(Default)]
pub(crate) struct DoubleColumn {
    values: Vec<f64>,
    index: HashMap<u64, u32>,
    last: Option<(u64, u32)>,
    keys: Vec<u32>,
}

impl DoubleColumn {
    /// An empty column with room for `rows` rows.
    pub(crate) fn with_capacity(rows: usize) -> Self {
        DoubleColumn {
            keys: Vec::with_capacity(rows),
            ..DoubleColumn::default()
        }
    }

    /// Appends a row: `value`, or a null (its bits are the key: −0.0 and
    /// 0.0 are two values).
    #[inline]
    pub(crate) fn push(&mut self, value: Option<f64>) {
        let key = value.map_or(NULL_KEY, |v| self.key(v));
        self.keys.push(key);
    }

    fn key(&mut self, value: f64) -> u32 {
        let bits = value.to_bits();
        if let Some((last, key)) = self.last
            && last == bits
        {
            return key;
        }
        let values = &mut self.values;
        let key = *self.index.entry(bits).or_insert_with(|| {
            values.push(value);
            (values.len() - 1) as u32
        });
        self.last = Some((bits, key));
        key
    }

    /// The rows as a chunk to encode.
    pub(crate) fn finish(self) -> Keyed {
        Keyed {
            values: Dictionary::Double(self.values),
            keys: self.keys,
        }
    }
}

/// A page's bytes compressed as the column asks (none or Snappy).
fn compress(compression: Compression, raw: Vec<u8>) -> ParquetResult<Bytes> {
    match compression {
        Compression::UNCOMPRESSED => Ok(Bytes::from(raw)),
        Compression::SNAPPY => snap::raw::Encoder::new()
            .compress_vec(&raw)
            .map(Bytes::from)
            .map_err(|e| ParquetError::External(Box::new(e))),
        other => Err(ParquetError::NYI(format!("{other} in a dictionary chunk"))),
    }
}

/// Encodes `column` as one column chunk of column `descr` (offsets from 0).
pub(crate) fn encode_keyed(
    descr: &ColumnDescPtr,
    props: &WriterPropertiesPtr,
    column: &Keyed,
) -> ParquetResult<(Bytes, ColumnCloseResult)> {
    let compression = props.compression(descr.path());
    let compress = |raw: Vec<u8>| compress(compression, raw);
    let nullable = descr.max_def_level() > 0;
    let (dictionary, distinct) = plain(&column.values);
    let bit_width = bits_for(distinct.saturating_sub(1) as u64);
    let mut sink = TrackedWrite::new(Vec::new());
    let mut offsets = OffsetIndexBuilder::new();
    let (mut compressed, mut uncompressed) = (0u64, 0u64);
    let data_offset;
    {
        let mut pages = SerializedPageWriter::new(&mut sink);
        let size = dictionary.len();
        let page = Page::DictionaryPage {
            buf: compress(dictionary)?,
            num_values: distinct as u32,
            encoding: Encoding::PLAIN,
            is_sorted: false,
        };
        let spec = pages.write_page(CompressedPage::new(page, size))?;
        compressed += spec.compressed_size as u64;
        uncompressed += spec.uncompressed_size as u64;
        data_offset = spec.bytes_written as i64;
        for keys in column.keys.chunks(PAGE_ROWS) {
            let raw = data_page(keys, nullable, bit_width);
            let size = raw.len();
            let page = Page::DataPage {
                buf: compress(raw)?,
                num_values: keys.len() as u32,
                encoding: Encoding::RLE_DICTIONARY,
                def_level_encoding: Encoding::RLE,
                rep_level_encoding: Encoding::RLE,
                statistics: None,
            };
            let spec = pages.write_page(CompressedPage::new(page, size))?;
            compressed += spec.compressed_size as u64;
            uncompressed += spec.uncompressed_size as u64;
            offsets.append_offset_and_size(spec.offset as i64, spec.compressed_size as i32);
            offsets.append_row_count(keys.len() as i64);
        }
        pages.close()?;
    }
    let rows = column.keys.len();
    let nulls = column.keys.iter().filter(|&&k| k == NULL_KEY).count() as u64;
    let mut metadata = ColumnChunkMetaData::builder(descr.clone())
        .set_compression(compression)
        .set_encodings(vec![
            Encoding::PLAIN,
            Encoding::RLE,
            Encoding::RLE_DICTIONARY,
        ])
        .set_num_values(rows as i64)
        .set_total_compressed_size(compressed as i64)
        .set_total_uncompressed_size(uncompressed as i64)
        .set_dictionary_page_offset(Some(0))
        .set_data_page_offset(data_offset);
    if let Some(statistics) = statistics(&column.values, nulls) {
        metadata = metadata.set_statistics(statistics);
    }
    let close = ColumnCloseResult {
        bytes_written: sink.bytes_written() as u64,
        rows_written: rows as u64,
        metadata: metadata.build()?,
        bloom_filter: None,
        column_index: None,
        offset_index: Some(offsets.build()),
    };
    Ok((Bytes::from(sink.into_inner()?), close))
}

/// The dictionary page's PLAIN values and their count.
fn plain(values: &Dictionary) -> (Vec<u8>, usize) {
    match values {
        Dictionary::Double(v) => (v.iter().flat_map(|x| x.to_le_bytes()).collect(), v.len()),
        Dictionary::Text(v) => {
            let mut out = Vec::new();
            for s in v {
                out.extend_from_slice(&(s.len() as u32).to_le_bytes());
                out.extend_from_slice(s.as_bytes());
            }
            (out, v.len())
        }
    }
}

/// A data page's uncompressed body: the definition levels (nullable
/// columns: 4-byte length, then the hybrid at 1 bit), then the bit width
/// and the keys of the non-null rows.
fn data_page(keys: &[u32], nullable: bool, bit_width: u8) -> Vec<u8> {
    let mut out = Vec::new();
    if nullable {
        let levels = hybrid(keys.iter().map(|&k| u64::from(k != NULL_KEY)), 1);
        out.extend_from_slice(&(levels.len() as u32).to_le_bytes());
        out.extend(levels);
    }
    out.push(bit_width);
    let present = keys
        .iter()
        .filter(|&&k| k != NULL_KEY)
        .map(|&k| u64::from(k));
    out.extend(hybrid(present, bit_width));
    out
}

/// Bits needed for values up to `max`.
fn bits_for(max: u64) -> u8 {
    (64 - max.leading_zeros()) as u8
}

/// The RLE/bit-packed hybrid of `values` at `bit_width` bits: runs of 8
/// or more equal values as RLE runs, the rest bit-packed in groups of 8
/// (the last group padded with zeros).
fn hybrid(values: impl Iterator<Item = u64>, bit_width: u8) -> Vec<u8> {
    let mut out = Vec::new();
    let mut literals: Vec<u64> = Vec::new();
    let mut run: Option<(u64, usize)> = None;
    for v in values {
        match &mut run {
            Some((value, count)) if *value == v => *count += 1,
            _ => {
                if let Some((value, count)) = run.take() {
                    close_run(&mut out, &mut literals, value, count, bit_width);
                }
                run = Some((v, 1));
            }
        }
    }
    if let Some((value, count)) = run {
        close_run(&mut out, &mut literals, value, count, bit_width);
    }
    if !literals.is_empty() {
        literals.resize(literals.len().next_multiple_of(8), 0);
        bit_packed(&mut out, &literals, bit_width);
    }
    out
}

/// Ends a run of `count` copies of `value`: short runs join the literals;
/// a long one first fills the literals up to a multiple of 8, which are
/// then bit-packed, and the rest is one RLE run.
fn close_run(out: &mut Vec<u8>, literals: &mut Vec<u64>, value: u64, count: usize, width: u8) {
    if count < 8 {
        literals.extend(std::iter::repeat_n(value, count));
        return;
    }
    // A bit-packed run holds whole groups of 8 (padding only at the end).
    let fill = (8 - literals.len() % 8) % 8;
    literals.extend(std::iter::repeat_n(value, fill));
    if !literals.is_empty() {
        bit_packed(out, literals, width);
        literals.clear();
    }
    varint(out, ((count - fill) as u64) << 1);
    let bytes = usize::from(width).div_ceil(8);
    out.extend_from_slice(&value.to_le_bytes()[..bytes]);
}

/// One bit-packed run of `values` (a multiple of 8), least significant
/// bit first.
fn bit_packed(out: &mut Vec<u8>, values: &[u64], width: u8) {
    varint(out, ((values.len() / 8) as u64) << 1 | 1);
    let (mut acc, mut bits) = (0u128, 0u32);
    for &v in values {
        acc |= u128::from(v) << bits;
        bits += u32::from(width);
        while bits >= 8 {
            out.push(acc as u8);
            acc >>= 8;
            bits -= 8;
        }
    }
    debug_assert_eq!(bits, 0, "groups of 8 values fill whole bytes");
}

/// `v` as an unsigned LEB128 varint.
fn varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push((v as u8) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

/// The chunk's min/max over its values (every value of the dictionary is
/// some row's) and its null count, none when every row is null; as the
/// crate's writer makes them, −0.0 the minimum and +0.0 the maximum of a
/// zero.
fn statistics(values: &Dictionary, nulls: u64) -> Option<Statistics> {
    match values {
        Dictionary::Double(v) => {
            let finite = v.iter().copied().filter(|x| !x.is_nan());
            let (min, max) = finite.fold(None, |acc: Option<(f64, f64)>, x| {
                Some(acc.map_or((x, x), |(lo, hi)| (lo.min(x), hi.max(x))))
            })?;
            let min = if min == 0.0 { -0.0 } else { min };
            let max = if max == 0.0 { 0.0 } else { max };
            Some(Statistics::double(
                Some(min),
                Some(max),
                None,
                Some(nulls),
                false,
            ))
        }
        Dictionary::Text(v) => {
            let min = v.iter().min()?;
            let max = v.iter().max()?;
            Some(Statistics::byte_array(
                Some(min.as_bytes().into()),
                Some(max.as_bytes().into()),
                None,
                Some(nulls),
                false,
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use arrow_array::cast::AsArray;
    use arrow_array::types::{Float64Type, Int8Type};
    use arrow_array::{Array, RecordBatch};
    use arrow_schema::{DataType, Field, Schema};
    use bytes::Bytes;
    use parquet::arrow::arrow_reader::{ArrowReaderOptions, ParquetRecordBatchReaderBuilder};
    use parquet::file::metadata::PageIndexPolicy;
    use rand::rngs::SmallRng;
    use rand::{Rng, SeedableRng};

    use super::{Dictionary, DoubleColumn, Keyed, NULL_KEY};
    use crate::files::{Column, Values, parquet_properties, write_parquet};

    const WORDS: [&str; 5] = ["reachable", "not_found", "", "undecided", "é"];

    /// Keys in runs of 1 to 300 (most short: literals, runs of 7, 8 and 9
    /// around the hybrid's group of 8) over `distinct` values, each row
    /// null with probability `nulls`.
    fn keys(rng: &mut SmallRng, rows: usize, distinct: u32, nulls: f64) -> Vec<u32> {
        let mut out = Vec::with_capacity(rows);
        while out.len() < rows {
            let run = match rng.random_range(0..10) {
                0..=5 => rng.random_range(1..4),
                6 => rng.random_range(7..10),
                7 => 8,
                8 => rng.random_range(10..40),
                _ => rng.random_range(40..300),
            };
            let key = if rng.random::<f64>() < nulls {
                NULL_KEY
            } else {
                rng.random_range(0..distinct)
            };
            out.extend(std::iter::repeat_n(key, run.min(rows - out.len())));
        }
        out
    }

    /// The values of `keys` (key k ↦ k/2 − 3) through [`DoubleColumn`].
    fn keyed_doubles(keys: &[u32]) -> (Keyed, Vec<Option<f64>>) {
        let values: Vec<Option<f64>> = keys
            .iter()
            .map(|&k| (k != NULL_KEY).then(|| 0.5 * f64::from(k) - 3.0))
            .collect();
        let mut column = DoubleColumn::with_capacity(values.len());
        values.iter().for_each(|&v| column.push(v));
        (column.finish(), values)
    }

    /// Chunks written from keys read back equal through the Parquet crate's
    /// own reader, page index included: dictionaries of 1 to 3 000 values
    /// (bit widths 0 to 12), no, some and only nulls, several data pages,
    /// two row groups.
    #[test]
    fn keyed_chunks_read_back_as_written() {
        let mut rng = SmallRng::seed_from_u64(3);
        let schema = Arc::new(Schema::new(vec![
            Field::new("x", DataType::Float64, true),
            Field::new(
                "s",
                DataType::Dictionary(Box::new(DataType::Int8), Box::new(DataType::Utf8)),
                false,
            ),
        ]));
        for (rows, distinct, nulls) in [
            (1000, 1, 0.0),
            (1000, 2, 0.3),
            (5000, 300, 0.5),
            (300_000, 3000, 0.2),
            (2000, 5, 1.0),
        ] {
            let mut expected_x = Vec::new();
            let mut expected_s = Vec::new();
            let mut groups = Vec::new();
            for _ in 0..2 {
                let (x, values) = keyed_doubles(&keys(&mut rng, rows, distinct, nulls));
                let words = distinct.min(WORDS.len() as u32);
                let s = keys(&mut rng, rows, words, 0.0);
                // The dictionary in the order of first appearance.
                let mut order: Vec<u32> = Vec::new();
                for &k in &s {
                    if !order.contains(&k) {
                        order.push(k);
                    }
                }
                let position = |k: u32| order.iter().position(|&o| o == k).expect("seen") as u32;
                expected_x.extend(values);
                expected_s.extend(s.iter().map(|&k| WORDS[k as usize]));
                let s = Keyed {
                    values: Dictionary::Text(order.iter().map(|&k| WORDS[k as usize]).collect()),
                    keys: s.iter().map(|&k| position(k)).collect(),
                };
                groups.push(vec![
                    Column::Values(Values::Keyed(x), None),
                    Column::Values(Values::Keyed(s), None),
                ]);
            }
            let mut file = Vec::new();
            let props = parquet_properties().build();
            write_parquet(&mut file, schema.clone(), props, groups).expect("written");
            let options =
                ArrowReaderOptions::new().with_page_index_policy(PageIndexPolicy::Required);
            let reader =
                ParquetRecordBatchReaderBuilder::try_new_with_options(Bytes::from(file), options)
                    .expect("a Parquet file")
                    .with_batch_size(1 << 20)
                    .build()
                    .expect("a reader");
            let batches: Vec<RecordBatch> = reader.map(|b| b.expect("a batch")).collect();
            let (mut x, mut s) = (Vec::new(), Vec::new());
            for batch in &batches {
                let column = batch.column(0).as_primitive::<Float64Type>();
                x.extend((0..column.len()).map(|i| column.is_valid(i).then(|| column.value(i))));
                let column = batch.column(1).as_dictionary::<Int8Type>();
                let words = column.values().as_string::<i32>();
                s.extend(
                    column
                        .keys()
                        .values()
                        .iter()
                        .map(|&k| words.value(k as usize).to_string()),
                );
            }
            assert_eq!(x, expected_x, "{distinct} values, nulls {nulls}: x");
            assert_eq!(s, expected_s, "{distinct} values: s");
        }
    }
}
