//! The climb search's open list, by partial expansion: an expanded stance
//! keeps its children compactly (foothold index and which foot moves),
//! sorted by their order, and only its best child not yet popped sits in
//! the heap. The pops come in the same order as if every child were pushed
//! at once (each child's key depends on its parent and itself only), with
//! memory of a few bytes a child instead of a heap entry each.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// A stance: the footholds (indices) of the physical feet A and B.
pub(super) type Stance = [usize; 2];

/// An entry's order: f = g + h, then h (deeper first among equals), then
/// for a goal stance (h = 0) the moving feet's travel so far (µm: the
/// shorter motion first), for the others the nearer foot's distance to the
/// goal (µm: progress first), then the travel, then g.
pub(super) type Key = (usize, usize, u64, u64, usize);

/// An expanded stance and its children, best first.
struct Family {
    /// The stance (`None` for the search's start: its one child is it).
    from: Option<Stance>,
    /// g of the family's stance.
    g: usize,
    /// Its travel so far (µm).
    travel: u64,
    /// Children: foothold index << 1 | moving foot (0: A, 1: B), sorted.
    children: Vec<u32>,
    /// How many children were put in the heap.
    pushed: usize,
}

/// One child in the heap: its key and stance, its family and rank.
type Item = Reverse<(Key, Stance, u32, u32)>;

/// A popped entry: the key, the stance reached, the stance it is reached
/// from (`None` for the start), with its g and travel.
#[derive(Debug, Clone, Copy)]
pub(super) struct Popped {
    pub(super) key: Key,
    pub(super) to: Stance,
    pub(super) from: Option<Stance>,
    item: (u32, u32),
}

impl Popped {
    /// g of the stance reached.
    pub(super) fn g(&self) -> usize {
        self.key.4
    }

    /// Travel (µm) to the stance reached.
    pub(super) fn travel(&self) -> u64 {
        self.key.3
    }
}

/// The open list.
pub(super) struct Open {
    families: Vec<Family>,
    heap: BinaryHeap<Item>,
}

impl Open {
    /// The open list holding the start with `key`.
    pub(super) fn new(start: Stance, key: Key) -> Self {
        let mut open = Open {
            families: vec![Family {
                from: None,
                g: 0,
                travel: 0,
                children: Vec::new(),
                pushed: 1,
            }],
            heap: BinaryHeap::new(),
        };
        open.heap.push(Reverse((key, start, 0, 0)));
        open
    }

    /// The stance child `code` of a stance `from` reaches.
    fn child(from: Stance, code: u32) -> Stance {
        let mut to = from;
        to[(code & 1) as usize] = (code >> 1) as usize;
        to
    }

    /// Adds the children `codes` (foothold << 1 | moving foot) of the
    /// expanded stance `from` (g, travel), ordered by `key` (the key of a
    /// child stance).
    pub(super) fn expand(
        &mut self,
        from: Stance,
        g: usize,
        travel: u64,
        mut codes: Vec<u32>,
        key: impl Fn(Stance) -> Key,
    ) {
        if codes.is_empty() {
            return;
        }
        let mut keyed: Vec<(Key, Stance, u32)> = codes
            .iter()
            .map(|&c| {
                let to = Self::child(from, c);
                (key(to), to, c)
            })
            .collect();
        keyed.sort_unstable();
        codes.clear();
        codes.extend(keyed.iter().map(|k| k.2));
        let family = self.families.len() as u32;
        let (first_key, first, _) = keyed[0];
        self.families.push(Family {
            from: Some(from),
            g,
            travel,
            children: codes,
            pushed: 1,
        });
        self.heap.push(Reverse((first_key, first, family, 0)));
    }

    /// The best entry, its family's next child put in the heap.
    pub(super) fn pop(
        &mut self,
        key: impl Fn(Stance, usize, u64, Stance) -> Key,
    ) -> Option<Popped> {
        let Reverse((k, to, family, rank)) = self.heap.pop()?;
        let f = &mut self.families[family as usize];
        let next = rank as usize + 1;
        if f.pushed == next && next < f.children.len() {
            f.pushed += 1;
            let from = f.from.expect("only the start's family has no stance");
            let child = Self::child(from, f.children[next]);
            let child_key = key(from, f.g, f.travel, child);
            self.heap
                .push(Reverse((child_key, child, family, next as u32)));
        }
        Some(Popped {
            key: k,
            to,
            from: self.families[family as usize].from,
            item: (family, rank),
        })
    }

    /// Puts a popped entry back (its sibling stays in the heap).
    pub(super) fn put_back(&mut self, p: Popped) {
        self.heap.push(Reverse((p.key, p.to, p.item.0, p.item.1)));
    }

    /// Whether the heap is empty.
    pub(super) fn is_empty(&self) -> bool {
        self.heap.is_empty()
    }
}
