//! The look-ahead tree: an append-only arena of nodes with index links, and read-only views.
//!
//! Node `i` has `M` per-model slots stored contiguously at `i * M .. (i + 1) * M` in flat
//! vectors: the model's state (kept only while the node may still be expanded), the discounted
//! reward sum along the path under that model, and whether the model is in a terminal state
//! there (see [`crate::TerminalLeaves`]). The children of a node are created together and therefore occupy a
//! contiguous index range, so a node stores only its first child and their number.

/// Marks the root's missing parent.
pub(crate) const NO_PARENT: u32 = u32::MAX;

/// One node of the arena.
#[derive(Clone, Debug)]
pub(crate) struct Node<A> {
    /// Index of the parent, [`NO_PARENT`] for the root.
    pub(crate) parent: u32,
    /// Index of the first child (meaningful only when `n_children > 0`).
    pub(crate) first_child: u32,
    /// Number of children; 0 for a leaf.
    pub(crate) n_children: u32,
    /// Depth, 0 for the root.
    pub(crate) depth: u32,
    /// Robust u-value: `min_m` of the path sums at a leaf, max over children elsewhere.
    pub(crate) u: f64,
    /// Robust b-value: `min_m` of the per-model upper bounds at a leaf, max over children
    /// elsewhere.
    pub(crate) b: f64,
    /// The action leading to this node; `None` for the root.
    pub(crate) action: Option<A>,
    /// Terminal in every model (see [`NodeRef::is_terminal`]).
    pub(crate) terminal: bool,
}

/// The arena: nodes plus the flat per-(node, model) data.
#[derive(Debug)]
pub(crate) struct Arena<S, A> {
    pub(crate) models: usize,
    pub(crate) nodes: Vec<Node<A>>,
    pub(crate) states: Vec<Option<S>>,
    pub(crate) sums: Vec<f64>,
    pub(crate) terminal: Vec<bool>,
}

impl<S, A> Arena<S, A> {
    pub(crate) fn new() -> Self {
        Self {
            models: 0,
            nodes: Vec::new(),
            states: Vec::new(),
            sums: Vec::new(),
            terminal: Vec::new(),
        }
    }

    /// Empties the arena for `models` models, keeping the allocations.
    pub(crate) fn clear(&mut self, models: usize) {
        self.models = models;
        self.nodes.clear();
        self.states.clear();
        self.sums.clear();
        self.terminal.clear();
    }

    pub(crate) fn view(&self) -> Tree<'_, A> {
        Tree { nodes: &self.nodes, sums: &self.sums, terminal: &self.terminal, models: self.models }
    }

    /// Bytes held by the arena's buffers (capacity, not length), not counting memory that the
    /// states themselves own on the heap.
    pub(crate) fn bytes(&self) -> usize {
        use std::mem::size_of;
        self.nodes.capacity() * size_of::<Node<A>>()
            + self.states.capacity() * size_of::<Option<S>>()
            + self.sums.capacity() * size_of::<f64>()
            + self.terminal.capacity() * size_of::<bool>()
    }
}

/// A read-only view of the planner's tree, valid until the next planning call.
///
/// Nodes are numbered in creation order: the root is 0, and the children of an expanded node
/// have consecutive indices in action order.
#[derive(Clone, Copy, Debug)]
pub struct Tree<'p, A> {
    nodes: &'p [Node<A>],
    sums: &'p [f64],
    terminal: &'p [bool],
    models: usize,
}

impl<'p, A: Copy> Tree<'p, A> {
    /// Number of nodes.
    #[must_use]
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the tree has no node (before the first planning call).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Number of models the tree was grown with.
    #[must_use]
    pub fn models(&self) -> usize {
        self.models
    }

    /// The root, if the tree is not empty.
    #[must_use]
    pub fn root(&self) -> Option<NodeRef<'p, A>> {
        self.node(0)
    }

    /// The node with the given index.
    #[must_use]
    pub fn node(&self, index: usize) -> Option<NodeRef<'p, A>> {
        (index < self.nodes.len()).then_some(NodeRef { tree: *self, index })
    }

    /// All nodes in index (creation) order.
    pub fn nodes(&self) -> impl ExactSizeIterator<Item = NodeRef<'p, A>> + 'p {
        let tree = *self;
        (0..self.nodes.len()).map(move |index| NodeRef { tree, index })
    }

    /// The leaves in index order: the authors' leaves list (when no leaf is skipped, i.e. for
    /// every rule but [`crate::TerminalLeaves::Skip`]).
    pub fn leaves(&self) -> impl Iterator<Item = NodeRef<'p, A>> + 'p {
        self.nodes().filter(NodeRef::is_leaf)
    }
}

/// One node of a [`Tree`].
#[derive(Clone, Copy, Debug)]
pub struct NodeRef<'p, A> {
    tree: Tree<'p, A>,
    index: usize,
}

impl<'p, A: Copy> NodeRef<'p, A> {
    fn raw(&self) -> &'p Node<A> {
        &self.tree.nodes[self.index]
    }

    /// Index in the arena (0 = root).
    #[must_use]
    pub fn index(&self) -> usize {
        self.index
    }

    /// Depth (0 = root).
    #[must_use]
    pub fn depth(&self) -> usize {
        self.raw().depth as usize
    }

    /// The action leading to this node; `None` for the root.
    #[must_use]
    pub fn action(&self) -> Option<A> {
        self.raw().action
    }

    /// Robust u-value (lower bound of the node's robust value).
    #[must_use]
    pub fn u(&self) -> f64 {
        self.raw().u
    }

    /// Robust b-value (upper bound of the node's robust value).
    #[must_use]
    pub fn b(&self) -> f64 {
        self.raw().b
    }

    /// Whether the node has not been expanded.
    #[must_use]
    pub fn is_leaf(&self) -> bool {
        self.raw().n_children == 0
    }

    /// Whether the node is terminal in every model: with absorbing terminals
    /// ([`crate::TerminalLeaves::is_absorbing`]), every model has reached a terminal state on the
    /// path to it; with [`crate::TerminalLeaves::Step`], every model's last transition, into this
    /// node, was terminal.
    #[must_use]
    pub fn is_terminal(&self) -> bool {
        self.raw().terminal
    }

    /// The discounted reward sum from the root to this node under model `m`, `None` if there is
    /// no such model.
    #[must_use]
    pub fn model_sum(&self, m: usize) -> Option<f64> {
        (m < self.tree.models).then(|| self.tree.sums[self.index * self.tree.models + m])
    }

    /// Whether the node is terminal in model `m`, in the sense of [`NodeRef::is_terminal`]
    /// (`None` if there is no such model).
    #[must_use]
    pub fn model_terminal(&self, m: usize) -> Option<bool> {
        (m < self.tree.models).then(|| self.tree.terminal[self.index * self.tree.models + m])
    }

    /// The parent, `None` for the root.
    #[must_use]
    pub fn parent(&self) -> Option<Self> {
        let parent = self.raw().parent;
        (parent != NO_PARENT).then_some(Self { tree: self.tree, index: parent as usize })
    }

    /// The children in action order (none for a leaf).
    pub fn children(&self) -> impl ExactSizeIterator<Item = NodeRef<'p, A>> + 'p {
        let raw = self.raw();
        let first = raw.first_child as usize;
        let tree = self.tree;
        (first..first + raw.n_children as usize).map(move |index| NodeRef { tree, index })
    }

    /// Writes the action sequence from the root to this node into `out` (cleared first).
    pub fn path_into(&self, out: &mut Vec<A>) {
        out.clear();
        let mut node = *self;
        while let (Some(action), Some(parent)) = (node.action(), node.parent()) {
            out.push(action);
            node = parent;
        }
        out.reverse();
    }

    /// The action sequence from the root to this node.
    #[must_use]
    pub fn path(&self) -> Vec<A> {
        let mut out = Vec::with_capacity(self.depth());
        self.path_into(&mut out);
        out
    }
}
