// The kiosk's own words (buttons, labels) in the languages a collection may
// offer; curators' text comes from the XML. The words live in strings.json,
// which `relume validate` reads too: a language is one more table there, keyed
// by its code as the collection's <languages> name it, with every key English
// has (tests/js/kiosk.test.mjs checks). English stands in, word by word, for a
// language without a table or a word its table lacks.

import STRINGS from './strings.json' with { type: 'json' };

export { STRINGS };

/** The kiosk's word `key` in `lang`, in English where a language lacks it. */
export function say(lang, key) {
  return STRINGS[lang]?.[key] ?? STRINGS.en[key] ?? key;
}

/** A number as `lang` writes it (at most three decimals). */
export function formatNumber(value, lang) {
  return new Intl.NumberFormat(lang).format(value);
}

/** A spectral band's name as shown ('IR' for ir), or visible light's in `lang` for none. */
export function bandName(band, lang) {
  return band ? band.toUpperCase() : say(lang, 'bandVisible');
}

/** The language's own name, for the switch. */
export function languageName(lang) {
  return STRINGS[lang]?.language ?? lang;
}

/** What the viewer says to a visitor (its `words` option), in `lang`. */
export function viewerWords(lang) {
  return { stillLoading: say(lang, 'stillLoading'), cannotShow: say(lang, 'cannotShow'), noWebgl: say(lang, 'noWebgl') };
}
