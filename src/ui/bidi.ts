/**
 * A name from a link, a map or a keyboard, shown inside a line of our own words: isolated in a
 * <bdi>, so right-to-left letters in it (its controls are already stripped, nav/typed.ts) cannot
 * reorder the distance or the bearing after it. DOM only.
 */
export function withName(before: string, name: string, after: string): Node[] {
  const bdi = document.createElement('bdi');
  bdi.className = 'name';
  bdi.textContent = name;
  return [document.createTextNode(before), bdi, document.createTextNode(after)];
}
