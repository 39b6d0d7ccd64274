// The kiosk's own words (buttons, labels) in the languages a collection may
// offer; curators' text comes from the XML. English stands in for the rest.

const STRINGS = {
  en: {
    composite: 'False-colour composite', 'channel-red': 'Red', 'channel-green': 'Green', 'channel-blue': 'Blue',
    'source-visible': 'Visible (luminance)', 'source-red': 'Visible red', 'source-green': 'Visible green', 'source-blue': 'Visible blue',
    'mode-map': 'Analysis map', studyMap: 'Map', 'map-lo': 'Lambertian outliers', 'map-lo-fit': 'Outliers of the fit',
    'map-od': 'Outlier directions', 'map-od-bright': 'Bright outlier directions', 'map-od-dark': 'Dark outlier directions',
    'unit-lo': 'sum of squared residuals (luminance 0–1)', 'unit-od': 'lights', probe: 'Probe', measure: 'Measure', exportPng: 'Export PNG',
    probeHint: 'Click a point on the coin, then a second to compare (keys: Shift+arrows move the coin, Enter takes the point under the cross)', measureHint: 'Click the two ends of what to measure (keys: Shift+arrows move the coin, Enter takes the point under the cross)',
    length: 'Length', noScale: 'No pixel size known: no ruler or scale bar', probeBackground: 'No surface there: probe a point on the coin',
    profileAxes: 'Each disc is every light direction seen from above (lx to the right, ly up), coloured by the luminance it gives the point',
    peakMean: 'peak / mean', light: 'light',
    language: 'English', home: 'Home', back: 'Back', categories: 'Collections', coins: 'Coins',
    obverse: 'Obverse', reverse: 'Reverse', flip: 'Turn the coin over', showMe: 'Show me',
    hotspots: 'Details to discover', close: 'Close', date: 'Date', mint: 'Mint', material: 'Material',
    weight: 'Weight', diameter: 'Diameter', credits: 'Credits', transcript: 'Transcript',
    idleTitle: 'Are you still there?', idleBody: 'Touch the screen to keep exploring. Starting over in',
    seconds: 's', attract: 'Touch to explore', demo: 'Demo content: invented coins rendered by relume synth',
    hint: 'Drag to move the light · pinch to zoom · two fingers to turn', noWebgl: 'This screen cannot show relightable images.',
    stillLoading: 'Part of the image is still loading', cannotShow: "This coin's image cannot be shown right now.",
    noCollection: 'The collection cannot be shown right now.', moreHotspots: 'and {n} more on the coin: zoom in to find them',
    enhance: 'How the coin is shown', 'mode-relight': 'Natural light', 'mode-specular': 'Shine', 'mode-shading': 'Relief only',
    study: 'For study: every rendering mode', studyMode: 'Rendering mode', studyBand: 'Spectral band', bandVisible: 'Visible light', 'mode-normals': 'Normals', 'mode-albedo': 'Albedo', 'mode-diffuse-gain': 'Diffuse gain', 'mode-unsharp-image': 'Unsharp mask', 'mode-unsharp-luminance': 'Unsharp mask, luminance', 'mode-unsharp-coefficients': 'Unsharp mask, coefficients', 'mode-unsharp-normals': 'Unsharp mask, normals', 'mode-detail': 'Multi-light detail',
  },
  fr: {
    composite: 'Composition en fausses couleurs', 'channel-red': 'Rouge', 'channel-green': 'Vert', 'channel-blue': 'Bleu',
    'source-visible': 'Visible (luminance)', 'source-red': 'Rouge visible', 'source-green': 'Vert visible', 'source-blue': 'Bleu visible',
    'mode-map': "Carte d'analyse", studyMap: 'Carte', 'map-lo': 'Écarts au modèle lambertien', 'map-lo-fit': "Écarts à l'ajustement",
    'map-od': 'Directions aberrantes', 'map-od-bright': 'Directions aberrantes claires', 'map-od-dark': 'Directions aberrantes sombres',
    'unit-lo': 'somme des carrés des écarts (luminance 0–1)', 'unit-od': 'lumières', probe: 'Sonde', measure: 'Mesurer', exportPng: 'Exporter en PNG',
    probeHint: 'Cliquez un point de la monnaie, puis un second pour comparer (clavier\u00a0: Maj+flèches déplacent la monnaie, Entrée prend le point sous la croix)', measureHint: 'Cliquez les deux extrémités à mesurer (clavier\u00a0: Maj+flèches déplacent la monnaie, Entrée prend le point sous la croix)',
    length: 'Longueur', noScale: "Taille du pixel inconnue\u00a0: ni règle ni barre d'échelle", probeBackground: 'Pas de surface ici\u00a0: sondez un point de la monnaie',
    profileAxes: 'Chaque disque montre toutes les directions de lumière vues de dessus (lx vers la droite, ly vers le haut), colorées par la luminance du point',
    peakMean: 'pic / moyenne', light: 'lumière',
    language: 'Français', home: 'Accueil', back: 'Retour', categories: 'Collections', coins: 'Monnaies',
    obverse: 'Avers', reverse: 'Revers', flip: 'Retourner la monnaie', showMe: 'Montrez-moi',
    hotspots: 'Détails à découvrir', close: 'Fermer', date: 'Date', mint: 'Atelier', material: 'Métal',
    weight: 'Poids', diameter: 'Diamètre', credits: 'Crédits', transcript: 'Transcription',
    idleTitle: 'Êtes-vous toujours là\u00a0?', idleBody: "Touchez l'écran pour continuer. Retour à l'accueil dans",
    seconds: 's', attract: 'Touchez pour explorer', demo: 'Contenu de démonstration\u00a0: monnaies inventées, rendues par relume synth',
    hint: 'Glissez pour déplacer la lumière · pincez pour zoomer · deux doigts pour tourner', noWebgl: "Cet écran ne peut pas afficher d'images réilluminables.",
    stillLoading: "Une partie de l'image est encore en cours de chargement", cannotShow: "L'image de cette monnaie ne peut pas être affichée pour le moment.",
    noCollection: 'La collection ne peut pas être affichée pour le moment.', moreHotspots: 'et {n} autres sur la monnaie\u00a0: zoomez pour les trouver',
    enhance: 'Affichage de la monnaie', 'mode-relight': 'Lumière naturelle', 'mode-specular': 'Éclat', 'mode-shading': 'Relief seul',
    study: 'Pour l\'étude\u00a0: tous les modes de rendu', studyMode: 'Mode de rendu', studyBand: 'Bande spectrale', bandVisible: 'Lumière visible', 'mode-normals': 'Normales', 'mode-albedo': 'Albédo', 'mode-diffuse-gain': 'Gain diffus', 'mode-unsharp-image': 'Masque flou', 'mode-unsharp-luminance': 'Masque flou, luminance', 'mode-unsharp-coefficients': 'Masque flou, coefficients', 'mode-unsharp-normals': 'Masque flou, normales', 'mode-detail': 'Détail multi-lumière',
  },
  de: {
    composite: 'Falschfarbenbild', 'channel-red': 'Rot', 'channel-green': 'Grün', 'channel-blue': 'Blau',
    'source-visible': 'Sichtbar (Leuchtdichte)', 'source-red': 'Sichtbares Rot', 'source-green': 'Sichtbares Grün', 'source-blue': 'Sichtbares Blau',
    'mode-map': 'Analysekarte', studyMap: 'Karte', 'map-lo': 'Abweichungen vom Lambert-Modell', 'map-lo-fit': 'Abweichungen von der Anpassung',
    'map-od': 'Abweichende Richtungen', 'map-od-bright': 'Helle abweichende Richtungen', 'map-od-dark': 'Dunkle abweichende Richtungen',
    'unit-lo': 'Summe der quadrierten Abweichungen (Leuchtdichte 0–1)', 'unit-od': 'Lichter', probe: 'Sonde', measure: 'Messen', exportPng: 'Als PNG exportieren',
    probeHint: 'Klicken Sie einen Punkt der Münze, dann einen zweiten zum Vergleich (Tasten: Umschalt+Pfeile verschieben die Münze, Eingabe nimmt den Punkt unter dem Kreuz)', measureHint: 'Klicken Sie die beiden Enden der Strecke (Tasten: Umschalt+Pfeile verschieben die Münze, Eingabe nimmt den Punkt unter dem Kreuz)',
    length: 'Länge', noScale: 'Pixelgröße unbekannt: kein Lineal, kein Maßstab', probeBackground: 'Dort ist keine Oberfläche: einen Punkt der Münze wählen',
    profileAxes: 'Jede Scheibe zeigt alle Lichtrichtungen von oben (lx nach rechts, ly nach oben), gefärbt nach der Leuchtdichte des Punkts',
    peakMean: 'Spitze / Mittel', light: 'Licht',
    language: 'Deutsch', home: 'Start', back: 'Zurück', categories: 'Sammlungen', coins: 'Münzen',
    obverse: 'Vorderseite', reverse: 'Rückseite', flip: 'Münze umdrehen', showMe: 'Zeig es mir',
    hotspots: 'Details entdecken', close: 'Schließen', date: 'Datierung', mint: 'Münzstätte', material: 'Material',
    weight: 'Gewicht', diameter: 'Durchmesser', credits: 'Nachweis', transcript: 'Transkript',
    idleTitle: 'Sind Sie noch da?', idleBody: 'Berühren Sie den Bildschirm, um weiterzumachen. Neustart in',
    seconds: 's', attract: 'Berühren zum Entdecken', demo: 'Demo-Inhalt: erfundene Münzen, gerendert mit relume synth',
    hint: 'Ziehen bewegt das Licht · Finger spreizen zoomt · zwei Finger drehen', noWebgl: 'Dieser Bildschirm kann keine Bilder mit beweglichem Licht zeigen.',
    stillLoading: 'Ein Teil des Bildes wird noch geladen', cannotShow: 'Das Bild dieser Münze kann gerade nicht angezeigt werden.',
    noCollection: 'Die Sammlung kann gerade nicht angezeigt werden.', moreHotspots: 'und {n} weitere auf der Münze: zum Finden hineinzoomen',
    enhance: 'Darstellung der Münze', 'mode-relight': 'Natürliches Licht', 'mode-specular': 'Glanz', 'mode-shading': 'Nur Relief',
    study: 'Für die Forschung: alle Darstellungsarten', studyMode: 'Darstellungsart', studyBand: 'Spektralband', bandVisible: 'Sichtbares Licht', 'mode-normals': 'Normalen', 'mode-albedo': 'Albedo', 'mode-diffuse-gain': 'Diffuse Verstärkung', 'mode-unsharp-image': 'Unscharfmaske', 'mode-unsharp-luminance': 'Unscharfmaske, Luminanz', 'mode-unsharp-coefficients': 'Unscharfmaske, Koeffizienten', 'mode-unsharp-normals': 'Unscharfmaske, Normalen', 'mode-detail': 'Mehrlicht-Details',
  },
};

/** The kiosk's word `key` in `lang`, in English where a language lacks it. */
export function say(lang, key) {
  return STRINGS[lang]?.[key] ?? STRINGS.en[key] ?? key;
}

/** A number as `lang` writes it (at most three decimals). */
export function formatNumber(value, lang) {
  return new Intl.NumberFormat(lang).format(value);
}

/** The language's own name, for the switch. */
export function languageName(lang) {
  return STRINGS[lang]?.language ?? lang;
}

/** What the viewer says to a visitor (its `words` option), in `lang`. */
export function viewerWords(lang) {
  return { stillLoading: say(lang, 'stillLoading'), cannotShow: say(lang, 'cannotShow'), noWebgl: say(lang, 'noWebgl') };
}
