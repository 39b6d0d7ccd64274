// The editor's own words. Curators' texts come from the XML, in every
// language of the collection; the editor itself speaks English for now.

const WORDS = {
  title: 'Relume editor', save: 'Save', saved: 'Saved', unsaved: 'Unsaved changes', undo: 'Undo', redo: 'Redo',
  previewKiosk: 'Preview kiosk', previewWebsite: 'Preview website', collection: 'Collection', categories: 'Categories',
  coins: 'Coins', obverse: 'Obverse', reverse: 'Reverse', newCoin: 'New coin', newCategory: 'New category',
  select: 'Select', circle: 'Circle', rect: 'Rectangle', polygon: 'Polygon', deleteHotspot: 'Delete hotspot',
  move: 'move hotspot', resize: 'resize hotspot', addPoint: 'add point', removePoint: 'remove point',
  addHotspot: 'add hotspot', removeHotspot: 'delete hotspot', default: 'default', missing: 'missing translation',
  missingDefault: 'missing: the default language must have this text', markupProblem: 'not well-formed markup',
  'field-title': 'Title', 'field-introduction': 'Introduction', 'field-name': 'Name', 'field-description': 'Description',
  'field-date': 'Date', 'field-mint': 'Mint', 'field-material': 'Material', 'field-credits': 'Credits',
  'field-story': 'Story', 'field-caption': 'Caption', 'field-transcript': 'Transcript',
  showMe: 'Show me', showTry: 'Try it', showUse: 'Use this view', showRemove: 'Remove', showNone: 'No "show me" yet: move the light and the view, then use this view.',
  mode: 'Mode', band: 'Band', visible: 'visible light', media: 'Media', addMedia: 'Add image, audio or video', removeMedia: 'Remove',
  weight: 'Weight', diameter: 'Diameter', unit: 'unit', inCategories: 'In categories', faces: 'Faces', source: 'Source',
  id: 'Id', create: 'Create', cancel: 'Cancel', sourceNone: '(none)',
  problems: 'Problems', valid: 'Valid: relume validate finds nothing wrong', line: 'line', source_view: 'XML',
  conflict: 'The file changed on disk since it was opened here; saving would lose those changes.',
  reload: 'Reload from disk (drops the edits made here)', keep: 'Keep editing', facesReady: 'Faces: up to date',
  facesBuilding: 'Faces: building', facesWaiting: 'Faces wait', facesFailed: 'Faces: build failed',
  faceMissing: 'This face is not built yet; it appears once the faces are built.', noSelection: 'Select a hotspot on the coin, or draw one.',
  drawHint: 'Drag on the coin to draw (polygon: click each point, double-click or Enter to close); Enter places one at the centre; Escape stops.',
  keysHint: 'Keys on a selected hotspot: arrows move (Shift: ×10), Alt+arrows resize, , and . pick a handle, A adds a point, Delete removes.',
  changedOnDisk: 'The file changed on disk.',
  pendingMarkup: 'Not saved: a text holds markup that is not well-formed (marked in red)',
  unreadable: 'The editor cannot show this collection until the problems below are mended in a text editor (relume validate lists them too); then reload this page.',
};

/** The editor's word for `key` (the key itself where none is written, so a gap shows). */
export function word(key) {
  return WORDS[key] ?? key;
}
